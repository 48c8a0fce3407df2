#pragma once
/// \file
/// The uniaxial compression test on the composed `bpcm::model<Config>`: the same sample, platens
/// and loading as `uniaxial::run` (uniaxial_compression.hpp), and in addition the replacement of
/// failed elements by particles as in the paper (§3.3, Fig. 8). An element whose cohesion or
/// tensile strength has softened to zero is deleted in the step it happens, and one particle
/// (`single_particle`) or a cluster (`random_cluster`) carries on its mass, momentum and stress
/// (Eqs. 22–23, 29–30); the particles touch each other and the remaining elements through the
/// brittle Mohr–Coulomb contact law with the rock's own strength (Eqs. 17–21), and the faces opened
/// by deleted elements touch through semi-springs. With `replace = none` the elements stay in the
/// mesh with their softened strength (the block-only run).
///
/// Everything runs in a fixed order from a seeded generator, so a run repeated with the same seed
/// is bit-identical.

#include <cstdint>
#include <string>
#include <vector>

#include "bpcm/solve/model.hpp"
#include "uniaxial_compression.hpp"

namespace uniaxial {

enum class replacement_mode { none, single, cluster };

inline replacement_mode replacement_from(const std::string& name) {
  if (name == "single") return replacement_mode::single;
  if (name == "cluster") return replacement_mode::cluster;
  if (name == "none") return replacement_mode::none;
  bpcm::fail("uniaxial_compression: --replace must be single, cluster or none, got '", name, "'");
}

struct model_options {
  replacement_mode replace = replacement_mode::single;
  int cluster_count = 12;  ///< particles per failed element for `cluster`
  std::uint64_t seed = 1;
};

template <int D, class Generation>
struct model_config {
  static constexpr int dim = D;
  using element = element_for<D>;
  using block_law = law;
  using contact_law = bpcm::brittle_mohr_coulomb;
  using generation = Generation;
  using damping = bpcm::local_damping;
};

template <int D, class Generation>
using model_for = bpcm::model<model_config<D, Generation>>;

/// Contact parameters of the rock for the particles that replace its elements (the same moduli
/// and strengths as the elements).
inline bpcm::brittle_mohr_coulomb::params rock_contacts(const options& o) {
  bpcm::contact_material c;
  c.young = o.youngs;
  c.poisson = o.poisson;
  c.friction_deg = o.friction_deg;
  c.cohesion = o.cohesion;
  c.tensile = o.tension;
  return bpcm::brittle_mohr_coulomb::from(c);
}

/// What the loop of run_model carries from step to step besides the model and the result: a
/// restart puts it back together with the model.
struct loop_state {
  double displacement = 0.0;  ///< platen travel so far (m)
  double next_sample = 0.0;   ///< axial strain of the next curve sample
};

/// The default hooks of run_model: a fresh run, nothing done between steps.
struct no_restore {
  template <class Model>
  void operator()(Model&, loop_state&, result&) const {}
};
struct no_step_hook {
  template <class Model>
  void operator()(const Model&, const loop_state&, const result&) const {}
};

/// Runs the test on `model<Config>` with generation policy `Generation`; `observe(model,
/// axial_strain, axial_stress, last)` is called at every curve sample. `r.particles` and
/// `r.replaced` count what replacement made. `restore(model, state, r)` is called once the
/// sample and its platens are set up, before the first step (a restart replaces all three
/// there), and `after_step(model, state, r)` after every step that does not end the run (where
/// checkpoints are written).
template <int D, class Generation, class Observer, class Restore = no_restore,
          class AfterStep = no_step_hook>
result run_model(const options& o, const model_options& mo, Observer&& observe,
                 model_for<D, Generation>* out = nullptr, Restore&& restore = Restore{},
                 AfterStep&& after_step = AfterStep{}) {
  bpcm::require(o.dim == D, "uniaxial: options.dim is ", o.dim, " but the run is ", D, "D");
  constexpr int axis = D - 1;
  const law::params p = material(o);
  model_for<D, Generation> local(mo.seed, bpcm::local_damping(o.damping));
  model_for<D, Generation>& m = out ? *out : local;
  m.settings.replacement = mo.replace != replacement_mode::none;
  m.settings.element_safety = o.safety;
  if constexpr (requires { m.generation_params.count; })
    m.generation_params.count = mo.cluster_count;
  m.add_block(sample_mesh<D>(o), {o.density, p}, 0);
  m.set_contact(0, 0, rock_contacts(o));
  auto& nodes = m.blocks.nodes;

  const double tol = 1e-9 * o.height;
  const auto top =
      bpcm::select_nodes(nodes, [&](const bpcm::vec<D>& x) { return x[axis] > o.height - tol; });
  const auto bottom =
      bpcm::select_nodes(nodes, [&](const bpcm::vec<D>& x) { return x[axis] < tol; });
  const double cp = std::sqrt(law::p_wave_modulus(p) / o.density);
  const double analytic_strain = analytical_ucs(o) / o.youngs;
  const double load_time = o.transits_to_peak * o.height / cp;
  const double velocity = analytic_strain * o.height / load_time;
  bpcm::prescribe_component(nodes, top, axis, -velocity);
  bpcm::prescribe_component(nodes, bottom, axis, 0.0);
  if (o.rough_platens) {
    for (int k = 0; k < D - 1; ++k) {
      bpcm::prescribe_component(nodes, top, k, 0.0);
      bpcm::prescribe_component(nodes, bottom, k, 0.0);
    }
  } else {
    for (int k = 0; k < D - 1; ++k) nodes.prescribe_component(bottom.front(), k, 0.0);
    if constexpr (D == 3) nodes.prescribe_component(bottom.back(), 1, 0.0);
  }
  for (auto i : top) nodes.v[i][axis] = 0.0;

  const double area = D == 2 ? o.width : o.width * o.width;
  result r;
  r.elements = m.blocks.elements.size();
  r.analytical_peak = analytical_ucs(o);
  m.use_stable_time_step();
  r.dt = m.time_step();
  const double max_strain = o.max_strain_factor * analytic_strain;
  const double sample_every = max_strain / o.samples;
  const double ramp = o.height / cp;
  loop_state state;
  restore(m, state, r);
  double& next_sample = state.next_sample;
  double& displacement = state.displacement;
  while (true) {
    const double t = m.time;
    // The platen speed for this step, from the step the model is about to take (it re-estimates
    // the stable step every few steps and after each replacement).
    const double v = velocity * std::min(1.0, (t + m.time_step()) / ramp);
    for (auto i : top)
      if (nodes.m[i] > 0.0) nodes.v_prescribed[i][axis] = -v;  // not a node that left
    m.step();
    displacement += v * (m.time - t);
    ++r.steps;
    const double strain = displacement / o.height;
    if (strain >= next_sample) {
      const double stress = bpcm::force_sum(nodes, top, axis) / area;
      next_sample += sample_every;
      const bool last = record_sample(r, strain, stress, max_strain, o.stop_fraction);
      observe(m, strain, stress, last);
      if (last) break;
    }
    after_step(m, state, r);
  }
  return r;
}

}  // namespace uniaxial
