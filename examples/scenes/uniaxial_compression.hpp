#pragma once
/// \file
/// The uniaxial compression test of the seed paper (§4, Fig. 8) as a reusable driver: a rock
/// prism between two rigid platens, frictionless (rollers) by default, the top one moving down at a
/// constant slow velocity, the bottom one fixed. The tests run it on small meshes; the example
/// program runs it on the paper's mesh and writes the curve and VTK frames.
///
/// Frictionless platens keep the stress uniform up to the peak, so the peak can be compared with
/// the analytical UCS = 2c·tan(45° + φ/2) (docs/theory.md §3.2). This block-only driver keeps
/// failed elements in the mesh with their softened strength; uniaxial_model.hpp runs the same test
/// on model<Config> with replacement by particles (what the example program uses).

#include <algorithm>
#include <cmath>
#include <numbers>
#include <type_traits>
#include <vector>

#include "bpcm/block.hpp"
#include "bpcm/law.hpp"
#include "bpcm/mesh/structured.hpp"

namespace uniaxial {

struct options {
  int dim = 2;
  double cohesion = 3e6;
  double tension = 1e6;
  double friction_deg = 45.0;
  double dilation_deg = 10.0;
  double youngs = 30e9;
  double poisson = 0.25;
  double density = 2500.0;
  double ultimate_shear_strain = 0.01;     ///< paper: 1 %
  double ultimate_tensile_strain = 0.001;  ///< paper: 0.1 %
  /// Eq. 14's θ_p: FLAC's tensile plastic strain (default) or the paper's bulk plastic strain.
  bpcm::mohr_coulomb_softening::tension_softening tension_measure =
      bpcm::mohr_coulomb_softening::tension_softening::tensile_plastic_strain;
  int elements = 7580;               ///< target element count (the mesh gets close to it)
  double width = 0.1, height = 0.2;  ///< 2D: 0.1 × 0.2 m; 3D: 0.1 × 0.1 × 0.2 m
  /// Rough platens hold the end faces laterally (no slip), which confines the ends and lifts the
  /// peak; the default frictionless rollers give the analytical UCS.
  bool rough_platens = false;
  /// Loading time to the analytical peak strain, in P-wave transit times over the height: large
  /// enough for a quasi-static response with local damping.
  double transits_to_peak = 100.0;
  /// The run stops at this multiple of the analytical peak strain, or earlier once the stress has
  /// dropped below `stop_fraction` of the peak.
  double max_strain_factor = 3.0;
  double stop_fraction = 0.2;
  /// Local damping coefficient (docs/theory.md §2.2). Lower than FLAC's static 0.8: local damping
  /// opposes the lateral expansion of the yielding sample like a confinement and lifts the peak
  /// (+1.6 % at 0.8, +0.5 % at 0.5 with 100 transits on 400 triangles).
  double damping = 0.5;
  double safety = 0.8;  ///< fraction of the element stable step
  int samples = 400;    ///< curve points up to max_strain_factor × peak strain
};

struct result {
  std::vector<double> strain, stress;  ///< axial strain and stress, compression positive
  double peak_stress = 0.0, peak_strain = 0.0;
  double analytical_peak = 0.0;
  int elements = 0;
  long steps = 0;
  double dt = 0.0;
};

using law = bpcm::mohr_coulomb_softening;

inline law::params material(const options& o) {
  law::properties p;
  p.elastic = bpcm::elastic_moduli::from_young_poisson(o.youngs, o.poisson);
  p.cohesion = o.cohesion;
  p.tension = o.tension;
  p.friction_deg = o.friction_deg;
  p.dilation_deg = o.dilation_deg;
  p.ultimate_shear_strain = o.ultimate_shear_strain;
  p.ultimate_tensile_strain = o.ultimate_tensile_strain;
  p.tension_measure = o.tension_measure;
  return law::params(p);
}

/// 2c·tan(45° + φ/2).
inline double analytical_ucs(const options& o) {
  return 2.0 * o.cohesion * std::tan((45.0 + 0.5 * o.friction_deg) * std::numbers::pi / 180.0);
}

/// Books one curve sample (strain, platen stress) in `r`, keeping the peak, and says whether it
/// is the last: the strain reached `max_strain`, or past the peak the stress dropped below
/// `stop_fraction` of it. Shared by the block-only run below and the model run
/// (uniaxial_model.hpp).
inline bool record_sample(result& r, double strain, double stress, double max_strain,
                          double stop_fraction) {
  r.strain.push_back(strain);
  r.stress.push_back(stress);
  if (stress > r.peak_stress) {
    r.peak_stress = stress;
    r.peak_strain = strain;
  }
  return strain >= max_strain ||
         (r.peak_stress > 0.0 && strain > r.peak_strain && stress < stop_fraction * r.peak_stress);
}

template <int D>
using element_for = std::conditional_t<D == 2, bpcm::tri3, bpcm::tet4>;

template <int D>
using system_for = bpcm::block_system<element_for<D>, law, bpcm::local_damping>;

/// Structured mesh with close to `o.elements` cells: 2 triangles per quad in 2D, 6 tetrahedra per
/// hexahedron in 3D, cells about as wide as they are tall.
template <int D>
bpcm::simplex_mesh<D> sample_mesh(const options& o) {
  bpcm::require(o.elements > 0, "uniaxial: the element count must be > 0, got ", o.elements);
  const double aspect = o.height / o.width;
  if constexpr (D == 2) {
    const int nx = std::max(1, static_cast<int>(std::lround(std::sqrt(o.elements / (2 * aspect)))));
    const int ny = std::max(1, static_cast<int>(std::lround(o.elements / (2.0 * nx))));
    return bpcm::structured_rectangle({0, 0}, {o.width, o.height}, nx, ny);
  } else {
    const int nx = std::max(1, static_cast<int>(std::lround(std::cbrt(o.elements / (6 * aspect)))));
    const int nz = std::max(1, static_cast<int>(std::lround(o.elements / (6.0 * nx * nx))));
    return bpcm::structured_box({0, 0, 0}, {o.width, o.width, o.height}, nx, nx, nz);
  }
}

/// Runs the test. `observe(system, axial_strain, axial_stress, last)` is called at every curve
/// sample; `last` is true for the final one.
template <int D, class Observer>
result run(const options& o, Observer&& observe) {
  bpcm::require(o.dim == D, "uniaxial: options.dim is ", o.dim, " but the run is ", D, "D");
  constexpr int axis = D - 1;  // loading direction: y in 2D, z in 3D
  const law::params p = material(o);
  system_for<D> sys{bpcm::local_damping(o.damping)};
  const bpcm::simplex_mesh<D> mesh = sample_mesh<D>(o);
  sys.add_body(mesh, {o.density, p});

  const double tol = 1e-9 * o.height;
  const auto top = bpcm::select_nodes(
      sys.nodes, [&](const bpcm::vec<D>& x) { return x[axis] > o.height - tol; });
  const auto bottom =
      bpcm::select_nodes(sys.nodes, [&](const bpcm::vec<D>& x) { return x[axis] < tol; });
  // Rollers: platen nodes are held along the axis only (frictionless platens). One bottom corner
  // (and in 3D a second one) stops the rigid-body motion across the axis without lateral force.
  const double cp = std::sqrt(law::p_wave_modulus(p) / o.density);
  const double analytic_strain = analytical_ucs(o) / o.youngs;
  const double load_time = o.transits_to_peak * o.height / cp;
  const double velocity = analytic_strain * o.height / load_time;
  bpcm::prescribe_component(sys.nodes, top, axis, -velocity);
  bpcm::prescribe_component(sys.nodes, bottom, axis, 0.0);
  if (o.rough_platens) {
    for (int k = 0; k < D - 1; ++k) {
      bpcm::prescribe_component(sys.nodes, top, k, 0.0);
      bpcm::prescribe_component(sys.nodes, bottom, k, 0.0);
    }
  } else {
    for (int k = 0; k < D - 1; ++k) sys.nodes.prescribe_component(bottom.front(), k, 0.0);
    if constexpr (D == 3) sys.nodes.prescribe_component(bottom.back(), 1, 0.0);
  }
  for (auto i : top) sys.nodes.v[i][axis] = 0.0;  // start from rest; the platen ramps up below

  const double area = D == 2 ? o.width : o.width * o.width;
  result r;
  r.elements = sys.elements.size();
  r.analytical_peak = analytical_ucs(o);
  r.dt = o.safety * sys.critical_time_step();
  const double max_strain = o.max_strain_factor * analytic_strain;
  const double sample_every = max_strain / o.samples;
  double next_sample = 0.0;
  // A short velocity ramp (one transit time) avoids launching a stress wave from the platen.
  const double ramp = o.height / cp;
  double displacement = 0.0;
  while (true) {
    const double t = sys.time;
    const double v = velocity * std::min(1.0, (t + r.dt) / ramp);
    for (auto i : top) sys.nodes.v_prescribed[i][axis] = -v;
    sys.clear_forces();
    sys.add_internal_forces(r.dt);
    sys.integrate(r.dt);
    displacement += v * r.dt;
    ++r.steps;
    const double strain = displacement / o.height;
    if (strain >= next_sample) {
      const double stress = bpcm::force_sum(sys.nodes, top, axis) / area;
      next_sample += sample_every;
      const bool last = record_sample(r, strain, stress, max_strain, o.stop_fraction);
      observe(sys, strain, stress, last);
      if (last) break;
    }
  }
  return r;
}

}  // namespace uniaxial
