// Block kernels: one Mohr–Coulomb update (plane-strain closed form and 3D eigen-solver paths)
// and one complete block step (stress update, internal forces, gather, leap-frog) per element.
#include <benchmark/benchmark.h>

#include "bpcm/block.hpp"
#include "bpcm/law.hpp"
#include "bpcm/mesh/structured.hpp"

namespace {

using law = bpcm::mohr_coulomb_softening;

law::params paper_rock() {
  law::properties p;
  p.elastic = bpcm::elastic_moduli::from_young_poisson(30e9, 0.25);
  p.cohesion = 3e6;
  p.tension = 1e6;
  p.friction_deg = 45;
  p.dilation_deg = 10;
  return law::params(p);
}

// A stress that stays on the shear surface: compression with lateral extension.
void mc_update(benchmark::State& state, bool general_frame) {
  const auto p = paper_rock();
  bpcm::voigt de = bpcm::voigt::Zero();
  de[0] = -1e-6;
  de[1] = 0.4e-6;
  if (general_frame) de[3] = 1e-7;  // a shear out of the plane: eigen-solver path
  bpcm::voigt s = bpcm::voigt::Zero();
  auto st = law::initial_state(p);
  for (int i = 0; i < 2000; ++i) law::update(p, st, s, de);  // onto the yield surface
  for (auto _ : state) {
    bpcm::voigt trial = s;
    auto copy = st;
    benchmark::DoNotOptimize(law::update(p, copy, trial, de));
    benchmark::DoNotOptimize(trial);
  }
  state.SetItemsProcessed(state.iterations());
}
void BM_mohr_coulomb_update_plane(benchmark::State& s) {
  mc_update(s, false);
}
void BM_mohr_coulomb_update_3d(benchmark::State& s) {
  mc_update(s, true);
}
BENCHMARK(BM_mohr_coulomb_update_plane);
BENCHMARK(BM_mohr_coulomb_update_3d);

template <class E>
void block_step(benchmark::State& state) {
  constexpr int D = E::dim;
  const int n = static_cast<int>(state.range(0));
  bpcm::block_system<E, law, bpcm::local_damping> sys{bpcm::local_damping(0.5)};
  if constexpr (D == 2) {
    sys.add_body(bpcm::structured_rectangle({0, 0}, {0.1, 0.2}, n, 2 * n), {2500.0, paper_rock()});
  } else {
    sys.add_body(bpcm::structured_box({0, 0, 0}, {0.1, 0.1, 0.2}, n, n, 2 * n),
                 {2500.0, paper_rock()});
  }
  // A uniform compression rate, so that every element does real work in the law.
  for (bpcm::index i = 0; i < sys.nodes.size(); ++i)
    sys.nodes.v[i][D - 1] = -0.01 * sys.nodes.x[i][D - 1] / 0.2;
  const double dt = 0.8 * sys.critical_time_step();
  for (auto _ : state) sys.step(dt);
  state.SetItemsProcessed(state.iterations() * sys.elements.size());
  state.counters["elements"] = sys.elements.size();
}
BENCHMARK(block_step<bpcm::tri3>)->Arg(10)->Arg(44);
BENCHMARK(block_step<bpcm::tet4>)->Arg(6);

}  // namespace

BENCHMARK_MAIN();
