// Block kernels: one Mohr–Coulomb update (plane-strain closed form and 3D eigen-solver paths)
// and one complete block step (stress update, internal forces, gather, leap-frog) per element,
// for tri3/tet4 with the elastic and the Mohr–Coulomb law; the same step on meshes in structured,
// shuffled and locality order; replacement throughput.
#include <benchmark/benchmark.h>

#include "bpcm/block.hpp"
#include "bpcm/law.hpp"
#include "bpcm/mesh.hpp"
#include "bpcm/solve/model.hpp"

#include <algorithm>
#include <numeric>
#include <random>
#include <type_traits>
#include <vector>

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

bpcm::linear_elastic::params elastic_rock() {
  return bpcm::linear_elastic::params{bpcm::elastic_moduli::from_young_poisson(30e9, 0.25)};
}

/// The structured body of the block-step benchmarks: about 2n² triangles (2D) or 6n³
/// tetrahedra (3D).
template <int D>
bpcm::simplex_mesh<D> benchmark_body(int n) {
  if constexpr (D == 2) {
    return bpcm::structured_rectangle({0, 0}, {0.1, 0.2}, n, 2 * n);
  } else {
    return bpcm::structured_box({0, 0, 0}, {0.1, 0.1, 0.2}, n, n, 2 * n);
  }
}

/// Times sys.step on `mesh` under a uniform compression rate, so that every element does real
/// work in the law; items = element-steps.
template <class E, class Law>
void time_block_steps(benchmark::State& state, const bpcm::simplex_mesh<E::dim>& mesh) {
  constexpr int D = E::dim;
  typename Law::params params;
  if constexpr (std::is_same_v<Law, law>) {
    params = paper_rock();
  } else {
    params = elastic_rock();
  }
  bpcm::block_system<E, Law, bpcm::local_damping> sys{bpcm::local_damping(0.5)};
  sys.add_body(mesh, {2500.0, params});
  for (bpcm::index i = 0; i < sys.nodes.size(); ++i)
    sys.nodes.v[i][D - 1] = -0.01 * sys.nodes.x[i][D - 1] / 0.2;
  const double dt = 0.8 * sys.critical_time_step();
  for (auto _ : state) sys.step(dt);
  state.SetItemsProcessed(state.iterations() * sys.elements.size());
  state.counters["elements"] = sys.elements.size();
  state.counters["element_steps_per_s"] = benchmark::Counter(
      static_cast<double>(sys.elements.size()), benchmark::Counter::kIsIterationInvariantRate);
}

/// One complete block step (stress update, internal forces, gather, leap-frog) of the
/// structured body of size n = range(0).
template <class E, class Law>
void block_step(benchmark::State& state) {
  time_block_steps<E, Law>(state, benchmark_body<E::dim>(static_cast<int>(state.range(0))));
}
BENCHMARK(block_step<bpcm::tri3, bpcm::linear_elastic>)->Arg(10)->Arg(44)->Arg(200);
BENCHMARK(block_step<bpcm::tri3, law>)->Arg(10)->Arg(44)->Arg(200);
// Few iterations in 3D: the compression would otherwise crush the fine mesh.
BENCHMARK(block_step<bpcm::tet4, bpcm::linear_elastic>)->Arg(6)->Arg(16)->Iterations(40);
BENCHMARK(block_step<bpcm::tet4, law>)->Arg(6)->Arg(16)->Iterations(40);

/// Node and element order: the block step of block_step on the structured body of size
/// n = range(0) with its nodes and elements as built (range(1) = 0), randomly shuffled (1, a
/// mesher or reader whose numbering scatters neighbours), or shuffled and then renumbered by
/// mesh/locality.hpp with the cells ordered by centroid Morton code (2) or by smallest node (3).
template <class E, class Law>
void block_order(benchmark::State& state) {
  constexpr int D = E::dim;
  auto mesh = benchmark_body<D>(static_cast<int>(state.range(0)));
  const auto order = state.range(1);
  if (order >= 1) {
    std::mt19937_64 rng(12345);
    auto random_order = [&rng](std::size_t size) {
      std::vector<bpcm::index> o(size);
      std::iota(o.begin(), o.end(), bpcm::index{0});
      std::shuffle(o.begin(), o.end(), rng);
      return o;
    };
    auto shuffle = bpcm::make_mesh_permutation(random_order(mesh.nodes.size()),
                                               random_order(mesh.cells.size()));
    mesh = bpcm::permuted(mesh, shuffle);
  }
  if (order == 2) bpcm::reorder_for_locality(mesh, bpcm::cell_order_key::centroid);
  if (order == 3) bpcm::reorder_for_locality(mesh, bpcm::cell_order_key::smallest_node);
  time_block_steps<E, Law>(state, mesh);
}
BENCHMARK(block_order<bpcm::tri3, bpcm::linear_elastic>)
    ->ArgsProduct({{200, 400}, {0, 1, 2, 3}})
    ->ArgNames({"n", "order"});
BENCHMARK(block_order<bpcm::tet4, bpcm::linear_elastic>)
    ->ArgsProduct({{16, 32}, {0, 1, 2, 3}})
    ->ArgNames({"n", "order"})
    ->Iterations(40);

/// Cost of the renumbering itself: reorder_for_locality of the shuffled structured body of size
/// n = range(0) (permutations and the renumbered copy); items = cells.
template <int D>
void locality_reorder(benchmark::State& state) {
  const auto built = benchmark_body<D>(static_cast<int>(state.range(0)));
  std::vector<bpcm::index> nodes(built.nodes.size()), cells(built.cells.size());
  std::iota(nodes.begin(), nodes.end(), bpcm::index{0});
  std::iota(cells.begin(), cells.end(), bpcm::index{0});
  std::mt19937_64 rng(12345);
  std::shuffle(nodes.begin(), nodes.end(), rng);
  std::shuffle(cells.begin(), cells.end(), rng);
  const auto shuffled = bpcm::permuted(built, bpcm::make_mesh_permutation(nodes, cells));
  for (auto _ : state) {
    auto mesh = shuffled;
    benchmark::DoNotOptimize(bpcm::reorder_for_locality(mesh).cell_order.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(built.cells.size()));
}
BENCHMARK(locality_reorder<2>)->Arg(400)->Unit(benchmark::kMillisecond);
BENCHMARK(locality_reorder<3>)->Arg(32)->Unit(benchmark::kMillisecond);

struct replace_2d {
  static constexpr int dim = 2;
  using element = bpcm::tri3;
  using block_law = law;
  using contact_law = bpcm::brittle_mohr_coulomb;
  using generation = bpcm::single_particle;
};

/// Replacement throughput: model::replace of every tenth element of a 2n² tri3 mesh (delete
/// it, generate its particle), then the one step that completes it (free facets, the new
/// particles' bonds and boundary contacts; a whole model step, so an upper bound on the
/// replacement cost); items = replaced elements.
void replacement(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  bpcm::contact_material c;
  c.young = 1e9;
  c.poisson = 0.25;
  c.friction_deg = 30;
  c.tensile = 1e6;
  c.cohesion = 1e6;
  long replaced = 0;
  bpcm::index elements = 0;
  for (auto _ : state) {
    state.PauseTiming();
    bpcm::model<replace_2d> m;
    m.add_block(bpcm::structured_rectangle({0, 0}, {1.0, 1.0}, n, n), {2500.0, paper_rock()}, 0);
    m.set_contact(0, 0, bpcm::brittle_mohr_coulomb::from(c));
    m.use_stable_time_step();
    m.step();
    elements = m.blocks.elements.size();
    state.ResumeTiming();
    for (bpcm::index e = 0; e < elements; e += 10) m.replace(e);
    m.step();  // the deferred part: free facets, bonds and boundary contacts of the particles
    replaced += (elements + 9) / 10;
    benchmark::DoNotOptimize(m.particles.size());
  }
  state.SetItemsProcessed(replaced);
  state.counters["mesh_elements"] = elements;
  state.counters["elements_per_s"] =
      benchmark::Counter(static_cast<double>(replaced), benchmark::Counter::kIsRate);
}
BENCHMARK(replacement)->Arg(20)->Arg(60)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
