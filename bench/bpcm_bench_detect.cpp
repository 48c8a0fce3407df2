// Contact detection benchmarks: narrow-phase kernels (ns per test) and broad phases on the same
// 3D scene, N particles over the free triangles of a block slab. Every broad-phase benchmark
// reports `contacts` = candidate pairs found (particle-particle + particle-facet box overlaps),
// which must agree between detect_pocm, detect_brute and detect_cgal for the same N.
#include <benchmark/benchmark.h>

#include <bpcm/detect.hpp>
#include <bpcm/mesh/structured.hpp>
#include <cmath>
#include <random>
#include <vector>

#ifdef BPCM_HAS_CGAL
#include <CGAL/box_intersection_d.h>
#endif

namespace {

template <int D>
struct scene {
  std::vector<bpcm::vec<D>> centres;
  std::vector<double> radii;
  std::vector<bpcm::vec<D>> nodes;
  std::vector<bpcm::facet<D>> facets;
  std::vector<bpcm::aabb<D>> boxes;
};

/// N particles (radius 0.8–1.2, or log-uniform 1:10 when `wide`) at solid fraction ~0.3 in a
/// cube of side L, over a block slab whose top face is z = 0 (y = 0 in 2D), meshed with
/// cells about the particle size; particles start at z = −1 so the bottom layer touches it.
template <int D>
const scene<D>& make_scene(int n, bool wide = false) {
  static std::vector<std::pair<std::pair<int, bool>, scene<D>>> cache;
  for (const auto& [key, s] : cache)
    if (key == std::make_pair(n, wide)) return s;
  if (cache.size() > 1) cache.erase(cache.begin());  // keep memory bounded at 10⁶
  scene<D> s;
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double volume = 0.0;
  for (int i = 0; i < n; ++i) {
    const double r = wide ? 0.5 * std::pow(10.0, unit(rng)) : 0.8 + 0.4 * unit(rng);
    s.radii.push_back(r);
    volume += bpcm::dimension<D>::ball_volume(r);
  }
  const double side = std::pow(volume / 0.3, 1.0 / D);
  for (int i = 0; i < n; ++i) {
    bpcm::vec<D> x;
    for (int k = 0; k < D; ++k) x[k] = side * unit(rng);
    x[D - 1] -= 1.0;
    s.centres.push_back(x);
  }
  const int cells = std::max(1, static_cast<int>(side / 2.0));
  bpcm::simplex_mesh<D> m;
  if constexpr (D == 3)
    m = bpcm::structured_box({0, 0, -2}, {side, side, 0}, cells, cells, 1);
  else
    m = bpcm::structured_rectangle({0, -2}, {side, 0}, cells, 1);
  s.nodes = m.nodes;
  s.facets = bpcm::free_facets<D>(m.nodes, m.cells);
  bpcm::facet_boxes<D>(s.nodes, s.facets, s.boxes);
  cache.emplace_back(std::make_pair(n, wide), std::move(s));
  return cache.back().second;
}

constexpr double margin = 0.05;  // contact tolerance + Verlet skin, as a simulation would use

template <int D, class Broad>
void run_broad(benchmark::State& state, Broad& broad, bool wide = false) {
  const auto& s = make_scene<D>(static_cast<int>(state.range(0)), wide);
  bpcm::candidate_pairs<D> out;
  broad.find(s.centres, s.radii, s.boxes, margin, out);  // steady state: buffers as in a run
  for (auto _ : state) {
    broad.find(s.centres, s.radii, s.boxes, margin, out);
    benchmark::DoNotOptimize(out.particle_particle.data());
  }
  state.counters["contacts"] =
      static_cast<double>(out.particle_particle.size() + out.particle_facet.size());
  state.counters["facets"] = static_cast<double>(s.facets.size());
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void detect_pocm(benchmark::State& state) {
  bpcm::pocm broad;
  run_broad<3>(state, broad);
  state.counters["cell"] = broad.last().cell_size;
  state.counters["hashed"] = broad.last().hashed;
}
BENCHMARK(detect_pocm)->RangeMultiplier(10)->Range(1000, 1000000)->Unit(benchmark::kMillisecond);

void detect_brute(benchmark::State& state) {
  bpcm::brute_force broad;
  run_broad<3>(state, broad);
}
BENCHMARK(detect_brute)->RangeMultiplier(10)->Range(1000, 10000)->Unit(benchmark::kMillisecond);

/// POCM followed by the narrow phase (particle pairs and particle–block contacts): `contacts`
/// here counts real contacts, not candidates.
void detect_pocm_narrow(benchmark::State& state) {
  const auto& s = make_scene<3>(static_cast<int>(state.range(0)));
  bpcm::pocm broad;
  bpcm::candidate_pairs<3> cand;
  std::vector<bpcm::particle_block_contact<3>> blocks;
  std::vector<bpcm::particle_pair_contact<3>> pairs;
  broad.find(s.centres, s.radii, s.boxes, margin, cand);
  for (auto _ : state) {
    broad.find(s.centres, s.radii, s.boxes, margin, cand);
    bpcm::particle_block_contacts<3>(s.centres, s.radii, s.nodes, s.facets, cand.particle_facet,
                                     0.0, blocks);
    bpcm::particle_pair_contacts<3>(s.centres, s.radii, cand.particle_particle, 0.0, pairs);
    benchmark::DoNotOptimize(blocks.data());
  }
  state.counters["contacts"] = static_cast<double>(blocks.size() + pairs.size());
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(detect_pocm_narrow)
    ->RangeMultiplier(10)
    ->Range(1000, 1000000)
    ->Unit(benchmark::kMillisecond);

/// The particle–block narrow phase alone on fixed candidates (slices of whole particles on the
/// threads, joined in order): OMP_NUM_THREADS=1 and 2 give its thread scaling.
void detect_particle_block(benchmark::State& state) {
  const auto& s = make_scene<3>(static_cast<int>(state.range(0)));
  bpcm::pocm broad;
  bpcm::candidate_pairs<3> cand;
  std::vector<bpcm::particle_block_contact<3>> blocks;
  broad.find(s.centres, s.radii, s.boxes, margin, cand);
  for (auto _ : state) {
    bpcm::particle_block_contacts<3>(s.centres, s.radii, s.nodes, s.facets, cand.particle_facet,
                                     0.0, blocks);
    benchmark::DoNotOptimize(blocks.data());
  }
  state.counters["candidates"] = static_cast<double>(cand.particle_facet.size());
  state.counters["contacts"] = static_cast<double>(blocks.size());
  state.counters["threads"] = bpcm::parallel_threads();
  state.SetItemsProcessed(state.iterations() * static_cast<long>(cand.particle_facet.size()));
}
BENCHMARK(detect_particle_block)->Arg(100000)->Unit(benchmark::kMillisecond);

/// Radius ratio 1:10 (radii log-uniform in [0.5, 5]): the default cell (the widest box) against
/// a cell of the mean box width 2 (E[r] + margin) = 2 (1.954 + 0.05) ≈ 4.0.
void detect_pocm_wide_default(benchmark::State& state) {
  bpcm::pocm broad;
  run_broad<3>(state, broad, true);
  state.counters["cell"] = broad.last().cell_size;
}
BENCHMARK(detect_pocm_wide_default)->Arg(100000)->Unit(benchmark::kMillisecond);

void detect_pocm_wide_meancell(benchmark::State& state) {
  bpcm::pocm broad(4.0);
  run_broad<3>(state, broad, true);
  state.counters["cell"] = broad.last().cell_size;
}
BENCHMARK(detect_pocm_wide_meancell)->Arg(100000)->Unit(benchmark::kMillisecond);

/// Cell size sweep at 10⁵ particles (second argument: cell edge × 10, in particle radii): the
/// default, the widest box 2 (1.2 + margin) = 2.5, should be near the best.
void detect_pocm_cell(benchmark::State& state) {
  bpcm::pocm broad(0.1 * static_cast<double>(state.range(1)));
  run_broad<3>(state, broad);
}
BENCHMARK(detect_pocm_cell)
    ->Args({100000, 15})
    ->Args({100000, 20})
    ->Args({100000, 25})
    ->Args({100000, 30})
    ->Args({100000, 40})
    ->Unit(benchmark::kMillisecond);

void detect_pocm_2d(benchmark::State& state) {
  bpcm::pocm broad;
  run_broad<2>(state, broad);
}
BENCHMARK(detect_pocm_2d)->Arg(100000)->Unit(benchmark::kMillisecond);

#ifdef BPCM_HAS_CGAL
/// CGAL's box_intersection_d (segment-tree streaming) on the same boxes and the same closed
/// topology: self intersection of the particle boxes, then particles against facets.
void detect_cgal(benchmark::State& state) {
  using box = CGAL::Box_intersection_d::Box_with_info_d<double, 3, int>;
  const auto& s = make_scene<3>(static_cast<int>(state.range(0)));
  std::size_t found = 0;
  std::vector<box> particles, facets;
  for (auto _ : state) {
    particles.clear();
    facets.clear();
    for (std::size_t i = 0; i < s.centres.size(); ++i) {
      const auto b = bpcm::particle_box<3>(s.centres[i], s.radii[i], margin);
      double lo[3] = {b.lo[0], b.lo[1], b.lo[2]}, hi[3] = {b.hi[0], b.hi[1], b.hi[2]};
      particles.emplace_back(lo, hi, static_cast<int>(i));
    }
    for (std::size_t f = 0; f < s.boxes.size(); ++f) {
      double lo[3] = {s.boxes[f].lo[0], s.boxes[f].lo[1], s.boxes[f].lo[2]};
      double hi[3] = {s.boxes[f].hi[0], s.boxes[f].hi[1], s.boxes[f].hi[2]};
      facets.emplace_back(lo, hi, static_cast<int>(f));
    }
    found = 0;
    auto count = [&found](const box&, const box&) { ++found; };
    CGAL::box_self_intersection_d(particles.begin(), particles.end(), count);
    CGAL::box_intersection_d(particles.begin(), particles.end(), facets.begin(), facets.end(),
                             count);
  }
  state.counters["contacts"] = static_cast<double>(found);
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(detect_cgal)->RangeMultiplier(10)->Range(1000, 1000000)->Unit(benchmark::kMillisecond);
#endif

/// Narrow-phase kernels over 1024 random centres near one feature: time per test.
template <class Kernel>
void run_kernel(benchmark::State& state, Kernel kernel) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.5, 1.5);
  std::vector<Eigen::Vector3d> centres(1024);
  for (auto& c : centres) c = {u(rng), u(rng), 0.6 * u(rng)};
  int hits = 0;
  for (auto _ : state)
    for (const auto& c : centres) hits += kernel(c) ? 1 : 0;
  benchmark::DoNotOptimize(hits);
  state.SetItemsProcessed(state.iterations() * static_cast<long>(centres.size()));
}

const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);

void kernel_point(benchmark::State& state) {
  run_kernel(state, [](const Eigen::Vector3d& x) { return bpcm::particle_point<3>(x, 0.5, a); });
}
void kernel_edge_2d(benchmark::State& state) {
  run_kernel(state, [](const Eigen::Vector3d& x) {
    return bpcm::particle_edge<2>(x.head<2>(), 0.5, a.head<2>(), b.head<2>());
  });
}
void kernel_edge_3d(benchmark::State& state) {
  run_kernel(state, [](const Eigen::Vector3d& x) { return bpcm::particle_edge<3>(x, 0.5, a, b); });
}
void kernel_face(benchmark::State& state) {
  run_kernel(state, [](const Eigen::Vector3d& x) { return bpcm::particle_face(x, 0.5, a, b, c); });
}
void kernel_facet_3d(benchmark::State& state) {
  run_kernel(state, [](const Eigen::Vector3d& x) {
    return bpcm::particle_facet<3>(x, 0.5, {a, b, c}, 0.0, {0, 0, 1});
  });
}
void kernel_particle_particle(benchmark::State& state) {
  run_kernel(state, [](const Eigen::Vector3d& x) {
    return bpcm::particle_particle<3>(x, 0.5, Eigen::Vector3d(0.5, 0.5, 0.0), 0.5);
  });
}
BENCHMARK(kernel_point);
BENCHMARK(kernel_edge_2d);
BENCHMARK(kernel_edge_3d);
BENCHMARK(kernel_face);
BENCHMARK(kernel_facet_3d);
BENCHMARK(kernel_particle_particle);

}  // namespace

BENCHMARK_MAIN();
