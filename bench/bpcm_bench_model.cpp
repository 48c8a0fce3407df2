// Google Benchmark: the coupled step of model<Config> on the paper-scale scenes of the two
// landslide examples, against the same particles stepped by the particle phase alone.
//
//   coupled/<scene>/threads:<t>   model::step() of the scene (blocks, particles, contacts of
//                                 every kind, replacement when elements fail);
//   particles/<scene>/threads:<t> a dem_system holding the model's particles, contact table,
//                                 contact states and Verlet skin, with the blocks frozen where they
//                                 are (prescribed nodes): the particle phase alone.
//
// Both report particle_steps_per_s (particles × steps per second) and steps_per_s; the ratio of
// the two particle_steps_per_s is the cost of the coupling. The scenes:
//   rsa:     examples/paper/rsa_slope at --scale paper (23,400 bonded soil discs, 19 elastic rock
//            blocks, the bed), after 200 steps under gravity;
//   bedding: examples/paper/bedding_slope at --scale paper (144 tri3 of softening rock on a 30°
//            plane), its lower half replaced by clusters of 100 particles (7,200 particles, Eq. 30
//            preloads), after 200 steps.
// Each scene is built once (the rsa packing takes about half a minute) and copied for every
// benchmark; every benchmark runs the same fixed number of steps, so the runs compare.
//
//   bpcm_bench_model --benchmark_repetitions=3

#include <benchmark/benchmark.h>

#include <algorithm>
#include <utility>
#include <vector>

#include "bpcm/solve/dem_system.hpp"
#include "scenes/bedding_scene.hpp"
#include "scenes/rsa_scene.hpp"

#if defined(_OPENMP)
#include <omp.h>
#endif

namespace {

constexpr int warm_steps = 200;
constexpr int timed_steps = 100;

const rsa::model& rsa_scene() {
  static const rsa::model m = [] {
    const rsa::geometry g = rsa::paper();
    rsa::model r(g.seed);
    rsa::build(r, g);
    r.use_stable_time_step();
    for (int s = 0; s < warm_steps; ++s) r.step();
    return r;
  }();
  return m;
}

const bedding::model<2>& bedding_scene() {
  static const bedding::model<2> m = [] {
    const bedding::geometry g = bedding::paper();
    bedding::model<2> b(g.seed);
    const bedding::scene s = bedding::build<2>(b, g);
    const auto& body = b.blocks.bodies[s.body];
    // The front half of the slide body (the elements below its mean height) fails at once.
    double mean_y = 0.0;
    std::vector<double> y(static_cast<std::size_t>(body.element_count));
    for (bpcm::index e = 0; e < body.element_count; ++e) {
      const auto x = b.blocks.coordinates(body.first_element + e);
      for (const auto& corner : x) y[static_cast<std::size_t>(e)] += corner[1] / 3.0;
      mean_y += y[static_cast<std::size_t>(e)] / static_cast<double>(body.element_count);
    }
    for (bpcm::index e = 0; e < body.element_count; ++e)
      if (y[static_cast<std::size_t>(e)] < mean_y) b.replace(body.first_element + e);
    b.use_stable_time_step();
    for (int s = 0; s < warm_steps; ++s) b.step();
    return b;
  }();
  return m;
}

void use_threads(benchmark::State& state) {
#if defined(_OPENMP)
  omp_set_num_threads(static_cast<int>(state.range(0)));
#else
  if (state.range(0) != 1) state.SkipWithError("built without OpenMP");
#endif
}

void report(benchmark::State& state, bpcm::index particles) {
  state.counters["particle_steps_per_s"] =
      benchmark::Counter(static_cast<double>(particles) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
  state.counters["steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["particles"] = static_cast<double>(particles);
}

/// The particle phase alone: the model's particles, table, states and skin in a dem_system whose
/// blocks are the model's live elements, frozen where they are.
template <class M>
auto frozen_blocks(const M& m) {
  constexpr int D = M::D;
  using dem = bpcm::dem_system<D, typename M::contact_law_type, typename M::damping_type,
                               typename M::broad_phase_type>;
  dem d(m.blocks.damping);
  d.particles = m.particles;
  d.table() = m.phase().table();
  d.contact_tolerance = m.settings.contact_tolerance;
  d.skin = bpcm::verlet_skin<D>(m.settings.verlet_skin);
  d.particles_per_chunk = m.settings.particles_per_chunk;
  d.lock_rotation = m.settings.lock_rotation;
  d.gravity = m.gravity();
  // The live cells, body by body; cell_of[e]: the dem_system's number of model element e.
  std::vector<bpcm::index> cell_of(static_cast<std::size_t>(m.blocks.elements.size()),
                                   bpcm::no_index);
  bpcm::index cells = 0;
  for (bpcm::index b = 0; b < static_cast<bpcm::index>(m.blocks.bodies.size()); ++b) {
    const auto& body = m.blocks.bodies[b];
    bpcm::simplex_mesh<D> mesh;
    for (bpcm::index n = 0; n < body.node_count; ++n)
      mesh.nodes.push_back(m.blocks.nodes.x[body.first_node + n]);
    for (bpcm::index e = body.first_element; e < body.first_element + body.element_count; ++e) {
      if (!m.blocks.elements.alive[e]) continue;
      auto cell = m.blocks.elements.nodes[e];
      for (auto& id : cell) id -= body.first_node;
      mesh.cells.push_back(cell);
      cell_of[static_cast<std::size_t>(e)] = cells++;
    }
    if (!mesh.cells.empty()) d.add_block(mesh, m.body_contact_material(b));
  }
  // Every contact state carries over (bonds, shear springs, preloads), the particle–block ones
  // renumbered to the dem_system's cells.
  using state = typename M::state;
  std::vector<std::pair<bpcm::contact_key, state>> items;
  const auto& h = m.history();
  for (bpcm::index i = 0; i < h.size(); ++i) {
    bpcm::contact_key k = h.keys()[static_cast<std::size_t>(i)];
    if (k.kind == bpcm::contact_kind::particle_block) k.b = cell_of[static_cast<std::size_t>(k.b)];
    items.push_back({k, h.state(i)});
  }
  std::sort(items.begin(), items.end(),
            [](const auto& x, const auto& y) { return x.first < y.first; });
  std::vector<bpcm::contact_key> keys;
  for (const auto& item : items) keys.push_back(item.first);
  bpcm::contact_history<state> renumbered;
  renumbered.merge(keys);
  for (std::size_t i = 0; i < items.size(); ++i)
    renumbered.state(static_cast<bpcm::index>(i)) = items[i].second;
  d.restore(renumbered);
  d.set_time_step(m.time_step(), true);
  return d;
}

template <class Scene>
void coupled(benchmark::State& state, Scene scene) {
  use_threads(state);
  auto m = scene();
  for (auto _ : state) m.step();
  report(state, m.particles.size());
}

template <class Scene>
void particles_alone(benchmark::State& state, Scene scene) {
  use_threads(state);
  auto d = frozen_blocks(scene());
  for (auto _ : state) d.step();
  report(state, d.particles.size());
}

void thread_args(benchmark::internal::Benchmark* b) {
  b->ArgName("threads")
      ->Arg(1)
      ->Arg(2)
      ->Iterations(timed_steps)
      ->UseRealTime()
      ->Unit(benchmark::kMillisecond);
}

BENCHMARK_CAPTURE(coupled, rsa, rsa_scene)->Apply(thread_args);
BENCHMARK_CAPTURE(particles_alone, rsa, rsa_scene)->Apply(thread_args);
BENCHMARK_CAPTURE(coupled, bedding, bedding_scene)->Apply(thread_args);
BENCHMARK_CAPTURE(particles_alone, bedding, bedding_scene)->Apply(thread_args);

}  // namespace

BENCHMARK_MAIN();
