// POCM against the brute-force reference on random scenes (uniform, clustered with far outliers,
// radius ratio 1:10, perturbed block meshes) in 2D and 3D: identical candidates and identical
// contact sets after the narrow phase. Verlet-skin reuse against rebuilding every step.
#include <doctest/doctest.h>

#include <array>
#include <bpcm/detect.hpp>
#include <random>

#include "scene.hpp"

using namespace bpcm;

namespace {
template <int D>
void check_scene(const scene::scene<D>& s, double tol, double margin, pocm& broad,
                 bool expect_hashed) {
  brute_force reference;
  const auto want = scene::detect<D>(reference, s, tol, margin);
  const auto got = scene::detect<D>(broad, s, tol, margin);
  CHECK(broad.last().hashed == expect_hashed);
  CHECK(got.candidates.particle_particle == want.candidates.particle_particle);
  CHECK(got.candidates.particle_facet == want.candidates.particle_facet);
  CHECK(scene::same_lists(got.blocks, want.blocks));
  CHECK(scene::same_lists(got.pairs, want.pairs));
  // The scene must exercise what it claims to: pair contacts, block contacts on every kind of
  // feature (vertex, edge, and face in 3D).
  CHECK(want.pairs.size() > 10);
  std::array<int, 3> kinds{0, 0, 0};
  for (const auto& c : want.blocks) ++kinds[static_cast<int>(c.hit.kind)];
  CHECK(kinds[0] > 0);
  CHECK(kinds[1] > 0);
  if (D == 3) CHECK(kinds[2] > 0);
}
}  // namespace

TEST_CASE_TEMPLATE("pocm equals brute force on random scenes", T, std::integral_constant<int, 2>,
                   std::integral_constant<int, 3>) {
  constexpr int D = T::value;
  const int n = D == 2 ? 3000 : 2500;
  const int cells = D == 2 ? 10 : 4;
  const double r0 = D == 2 ? 0.3 : 0.9;
  pocm broad;
  SUBCASE("uniform") {
    check_scene<D>(scene::make<D>(scene::layout::uniform, n, cells, r0, 11), 0.0, 0.0, broad,
                   false);
  }
  SUBCASE("uniform with tolerance and margin") {
    check_scene<D>(scene::make<D>(scene::layout::uniform, n, cells, r0, 12), 0.05, 0.15, broad,
                   false);
  }
  SUBCASE("clustered, with outliers far away (hashed grid)") {
    check_scene<D>(scene::make<D>(scene::layout::clustered, n, cells, 0.5 * r0, 13), 0.0, 0.0,
                   broad, true);
  }
  SUBCASE("radius ratio 1:10") {
    check_scene<D>(scene::make<D>(scene::layout::wide_ratio, n / 2, cells, 0.3 * r0, 14), 0.0, 0.0,
                   broad, false);
  }
  SUBCASE("particles over one corner of the block: facet boxes clipped to the particle region") {
    check_scene<D>(scene::make<D>(scene::layout::corner, n, cells, 0.5 * r0, 18), 0.0, 0.0, broad,
                   false);
  }
  SUBCASE("fixed cell sizes, tiny and huge") {
    const auto s = scene::make<D>(scene::layout::uniform, n, cells, r0, 15);
    pocm tiny(0.3 * r0), huge(50.0);
    check_scene<D>(s, 0.0, 0.0, tiny, false);
    check_scene<D>(s, 0.0, 0.0, huge, false);
  }
  SUBCASE("a second call with other data reuses buffers, not results") {
    check_scene<D>(scene::make<D>(scene::layout::clustered, n, cells, 0.5 * r0, 16), 0.0, 0.0,
                   broad, true);
    check_scene<D>(scene::make<D>(scene::layout::uniform, n, cells, r0, 17), 0.0, 0.0, broad,
                   false);
  }
}

TEST_CASE("broad phases reject bad input and accept empty scenes") {
  pocm broad;
  candidate_pairs<2> out;
  out.particle_particle.emplace_back(0, 1);
  const std::vector<vec<2>> none;
  broad.find(none, std::vector<double>{}, std::vector<aabb<2>>{}, 0.0, out);
  CHECK(out.particle_particle.empty());
  const std::vector<vec<2>> x{{0, 0}, {1, 0}};
  const auto count = scene::error_of(
      [&] { broad.find(x, std::vector<double>{1.0}, std::vector<aabb<2>>{}, 0.0, out); });
  CHECK(count.rfind("bpcm: broad phase: 2 centres but 1 radii", 0) == 0);
  const auto margin = scene::error_of([&] {
    broad.find(x, std::vector<double>{1.0, 1.0}, std::vector<aabb<2>>{}, -1.0, out);
  });
  CHECK(margin.find("margin must be >= 0, got -1") != std::string::npos);
  const std::vector<vec<2>> bad{{0, 0}, {std::nan(""), 0}};
  const auto nan = scene::error_of([&] {
    brute_force{}.find(bad, std::vector<double>{1.0, 1.0}, std::vector<aabb<2>>{}, 0.0, out);
  });
  CHECK(nan.find("particle 1") != std::string::npos);
  CHECK(scene::error_of([] { pocm p(-1.0); }).find("cell size") != std::string::npos);
}

TEST_CASE_TEMPLATE("Verlet skin: reused candidates give the contacts of a fresh detection", T,
                   std::integral_constant<int, 2>, std::integral_constant<int, 3>) {
  constexpr int D = T::value;
  auto s = scene::make<D>(scene::layout::uniform, D == 2 ? 800 : 600, D == 2 ? 8 : 3,
                          D == 2 ? 0.3 : 0.9, 21);
  const double tol = 0.02, skin = D == 2 ? 0.12 : 0.3;
  verlet_skin<D> verlet(skin);
  pocm broad, fresh_broad;
  candidate_pairs<D> cand;
  std::vector<aabb<D>> boxes;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  const double step = skin / 8.0;  // random walk: a few steps fit in half a skin
  int rebuilds = 0, steps = 0;
  for (; steps < 30; ++steps) {
    if (verlet.needs_rebuild(s.centres, s.mesh.nodes)) {
      facet_boxes<D>(s.mesh.nodes, s.facets, boxes);
      broad.find(s.centres, s.radii, boxes, verlet.margin(tol), cand);
      verlet.rebuilt(s.centres, s.mesh.nodes);
      ++rebuilds;
    }
    std::vector<particle_block_contact<D>> blocks;
    std::vector<particle_pair_contact<D>> pairs;
    particle_block_contacts<D>(s.centres, s.radii, s.mesh.nodes, s.facets, cand.particle_facet, tol,
                               blocks);
    particle_pair_contacts<D>(s.centres, s.radii, cand.particle_particle, tol, pairs);
    const auto fresh = scene::detect<D>(fresh_broad, s, tol, tol);
    CHECK(scene::same_lists(blocks, fresh.blocks));
    CHECK(scene::same_lists(pairs, fresh.pairs));
    CHECK(fresh.blocks.size() > 5);
    for (auto& x : s.centres)
      for (int k = 0; k < D; ++k) x[k] += step * g(rng) / std::sqrt(double(D));
    for (auto& x : s.mesh.nodes)
      for (int k = 0; k < D; ++k) x[k] += 0.5 * step * g(rng) / std::sqrt(double(D));
  }
  CHECK(rebuilds > 1);      // the skin was exceeded and detected
  CHECK(rebuilds < steps);  // and the candidates were reused in between
  verlet.invalidate();
  CHECK(verlet.needs_rebuild(s.centres, s.mesh.nodes));
}
