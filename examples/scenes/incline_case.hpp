#pragma once
/// \file
/// A block on a fixed inclined block (docs/theory.md §5, the CDEM block contact): both are meshed
/// (tri3 squares in 2D, tet4 cubes in 3D), rotated by the slope angle θ, and touch only through
/// semi-springs (and semi-edges in 3D) with friction φj and, optionally, a bonded interface of
/// cohesion cj (and the same tensile strength). The example program and the tests in
/// tests/couple run it.
///
/// What to expect. With A the contact area and m the block mass, the interface holds when
///     m g sinθ ≤ cj A + m g cosθ tanφj,
/// and otherwise the block slides from rest with s = a t²/2. The contact law is brittle
/// (law/brittle_mohr_coulomb.hpp): a semi-spring whose shear force reaches F_n tanφ + c A_s loses
/// its cohesion for good. Above the threshold the bonds therefore break while the scene is
/// loaded (`settle`), and the block then slides with the frictional acceleration
///     a = g (sinθ − cosθ tanφj),
/// not with the g (sinθ − cosθ tanφj) − cj A/m of a cohesion that keeps acting. Below the
/// threshold, cohesion holds a block that friction alone would let slide. Because the normal
/// force is not uniform along the interface (the weight acts above it and tilts the pressure
/// towards the lower edge), the first bonds to break are at the upper edge: the bonded interface
/// gives way somewhat below the threshold of the uniform formula, so the tests stay clear of it.

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <type_traits>

#include "bpcm/block.hpp"
#include "bpcm/law.hpp"
#include "bpcm/mesh/structured.hpp"
#include "bpcm/solve/model.hpp"

namespace incline {

struct options {
  int dim = 2;
  double slope_deg = 30.0;
  double friction_deg = 20.0;
  double cohesion = 0.0;  ///< cj (Pa); > 0 bonds the interface with cj and a tension of cj
  double duration = 1.0;  ///< s
  double size = 0.5;      ///< block edge (m)
  double density = 2500.0;
  double youngs = 1e8;
  double poisson = 0.25;
  double gravity = 9.81;
  double settle_time = 0.05;  ///< loading under local damping before the clock starts (s)
  double sample_every = 1e-3;
  /// Cells of the bed along the slope (16 L long); 0: 32 in 2D (0.5 L each), 4 in 3D (4 L).
  int bed_cells = 0;
};

template <int D>
struct config {
  static constexpr int dim = D;
  using element = std::conditional_t<D == 2, bpcm::tri3, bpcm::tet4>;
  using block_law = bpcm::linear_elastic;
  using contact_law = bpcm::brittle_mohr_coulomb;
  using generation = bpcm::single_particle;
};

inline double radians(double deg) {
  return deg * std::numbers::pi / 180.0;
}

/// The analytical expectation (see the file comment).
struct prediction {
  double mass = 0.0, area = 0.0;
  double driving = 0.0;     ///< m g sinθ (N)
  double resistance = 0.0;  ///< cj A + m g cosθ tanφj (N)
  double frictional_acceleration = 0.0;
  bool holds() const { return driving <= resistance; }
  /// s(t) = a t²/2 with the frictional a when the interface does not hold, else 0.
  double distance(double t) const {
    return holds() ? 0.0 : 0.5 * std::max(frictional_acceleration, 0.0) * t * t;
  }
};

inline prediction predict(const options& o) {
  const double th = radians(o.slope_deg), ph = radians(o.friction_deg);
  prediction p;
  p.area = std::pow(o.size, o.dim - 1);
  p.mass = o.density * std::pow(o.size, o.dim);
  p.driving = p.mass * o.gravity * std::sin(th);
  p.resistance = o.cohesion * p.area + p.mass * o.gravity * std::cos(th) * std::tan(ph);
  p.frictional_acceleration = o.gravity * (std::sin(th) - std::cos(th) * std::tan(ph));
  return p;
}

struct result {
  double s = 0.0;  ///< distance slid along the slope (m), block centroid
  double time = 0.0;
  long long steps = 0;
  double dt = 0.0;
  std::size_t contacts = 0;  ///< block–block contacts at the end
};

template <int D>
bpcm::vec<D> down_slope(double theta) {
  bpcm::vec<D> d = bpcm::vec<D>::Zero();
  d[0] = std::cos(theta);
  d[D - 1] = -std::sin(theta);
  return d;
}

/// What the loop of run carries besides the model: a restart puts it back with the model.
template <int D>
struct loop_state {
  bpcm::vec<D> start = bpcm::vec<D>::Zero();  ///< block centroid when the clock started
  double next_sample = 0.0;                   ///< time of the next observe call (s)
};

/// The default hooks of run: a fresh run (returns false: nothing restored), nothing between steps.
struct no_restore {
  template <class Model, class State>
  bool operator()(Model&, State&) const {
    return false;
  }
};
struct no_step_hook {
  template <class Model, class State>
  void operator()(const Model&, const State&) const {}
};

/// Runs the case; `observe(t, s)` is called every `sample_every` seconds of the run (and at t = 0).
/// `restore(model, state)` is called once the scene is built; when it returns true (a restart
/// replaced the model and the state) the settling and the t = 0 sample are skipped.
/// `after_step(model, state)` is called after every step (where checkpoints are written).
template <int D, class Observer, class Restore = no_restore, class AfterStep = no_step_hook>
result run(const options& o, Observer&& observe, Restore&& restore = Restore{},
           AfterStep&& after_step = AfterStep{}) {
  bpcm::require(o.dim == D, "block_on_incline: options.dim is ", o.dim, " but the run is ", D, "D");
  bpcm::require(o.slope_deg > 0.0 && o.slope_deg < 90.0,
                "block_on_incline: the slope must be in (0, 90) degrees, got ", o.slope_deg);
  bpcm::require(o.friction_deg >= 0.0 && o.friction_deg < 90.0,
                "block_on_incline: the friction angle must be in [0, 90) degrees, got ",
                o.friction_deg);
  bpcm::require(o.cohesion >= 0.0, "block_on_incline: the cohesion must be >= 0, got ", o.cohesion);
  bpcm::require(o.duration > 0.0, "block_on_incline: the time must be > 0, got ", o.duration);
  const double theta = radians(o.slope_deg);
  const double L = o.size;
  bpcm::model<config<D>> m;
  bpcm::simplex_mesh<D> bed, top;
  // The bed runs from 4L up-slope to 12L down-slope of the block, one cell thick.
  bpcm::require(o.bed_cells >= 0, "block_on_incline: bed_cells must be >= 0, got ", o.bed_cells);
  const int cells = o.bed_cells > 0 ? o.bed_cells : (D == 2 ? 32 : 4);
  if constexpr (D == 2) {
    bed = bpcm::structured_rectangle({-4 * L, -L}, {12 * L, 0}, cells, 1);
    top = bpcm::structured_rectangle({0, 0}, {L, L}, 2, 2);
    const Eigen::Rotation2Dd rot(-theta);  // +x goes down the slope
    for (auto& x : bed.nodes) x = rot * x;
    for (auto& x : top.nodes) x = rot * x;
  } else {
    bed = bpcm::structured_box({-4 * L, -L, -L}, {12 * L, 2 * L, 0}, cells, 1, 1);
    top = bpcm::structured_box({0, 0, 0}, {L, L, L}, 2, 2, 2);
    const Eigen::AngleAxisd rot(theta, Eigen::Vector3d::UnitY());  // (1,0,0) → (cosθ, 0, −sinθ)
    for (auto& x : bed.nodes) x = rot * x;
    for (auto& x : top.nodes) x = rot * x;
  }
  const bpcm::linear_elastic::params ep{
      bpcm::elastic_moduli::from_young_poisson(o.youngs, o.poisson)};
  const bpcm::block_material<bpcm::linear_elastic> rock{o.density, ep};
  const bpcm::index bed_body = m.add_block(bed, rock, 0);
  const bpcm::index block = m.add_block(top, rock, 1);
  m.fix_body(bed_body);
  bpcm::contact_material interface;
  interface.young = o.youngs;
  interface.poisson = o.poisson;
  interface.friction_deg = o.friction_deg;
  interface.cohesion = o.cohesion;
  interface.tensile = o.cohesion;
  const auto p = bpcm::brittle_mohr_coulomb::from(interface);
  m.set_contact(0, 1, p);
  m.set_contact(0, 0, p);
  m.set_contact(1, 1, p);
  // The block is placed exactly on the bed (gap 0 up to round-off): a tolerance of 1e-9 L lets
  // every semi-spring of the interface see its target at the first detection, where a bond forms.
  m.settings.contact_tolerance = 1e-9 * L;
  if (o.cohesion > 0.0) m.bond_bodies(bed_body, block);
  m.set_gravity((-o.gravity * bpcm::vec<D>::Unit(D - 1)).eval());
  m.use_stable_time_step();

  auto centroid = [&] {
    const auto& b = m.blocks.bodies[block];
    bpcm::vec<D> c = bpcm::vec<D>::Zero();
    for (bpcm::index n = b.first_node; n < b.first_node + b.node_count; ++n)
      c += m.blocks.nodes.x[n];
    return (c / static_cast<double>(b.node_count)).eval();
  };
  loop_state<D> state;
  if (!restore(m, state)) {
    m.settle(o.settle_time);
    state.start = centroid();
    observe(0.0, 0.0);
    state.next_sample = o.sample_every;
  }
  const bpcm::vec<D>& start = state.start;
  double& next = state.next_sample;
  const bpcm::vec<D> down = down_slope<D>(theta);
  m.run_until(o.duration, [&](const auto& model) {
    if (model.time >= next - 1e-12) {
      observe(model.time, (centroid() - start).dot(down));
      next += o.sample_every;
    }
    after_step(model, state);
  });
  result r;
  r.s = (centroid() - start).dot(down);
  r.time = m.time;
  r.steps = m.step_count;
  r.dt = m.time_step();
  r.contacts = m.block_contacts().size();
  return r;
}

}  // namespace incline
