// The rule that turns per-facet hits into one contact per particle–block pair
// (detect/particle_block.hpp, docs/conventions.md): convex corners, concave corners, vertices
// shared by many cells, particles behind a facet.
#include <doctest/doctest.h>

#include <algorithm>
#include <bpcm/detect.hpp>
#include <bpcm/mesh/structured.hpp>
#include <cmath>
#if defined(_OPENMP)
#include <omp.h>
#endif

using namespace bpcm;
using doctest::Approx;

namespace {
template <int D>
std::vector<particle_block_contact<D>> contacts_of(const std::vector<vec<D>>& nodes,
                                                   const std::vector<facet<D>>& facets,
                                                   const vec<D>& centre, double radius) {
  std::vector<vec<D>> c{centre};
  std::vector<double> r{radius};
  std::vector<aabb<D>> boxes;
  facet_boxes<D>(nodes, facets, boxes);
  candidate_pairs<D> cand;
  brute_force{}.find(c, r, boxes, 0.0, cand);
  std::vector<particle_block_contact<D>> out;
  particle_block_contacts<D>(c, r, nodes, facets, cand.particle_facet, 0.0, out);
  return out;
}
}  // namespace

TEST_CASE("convex corner of one cell: one vertex contact, not one per edge") {
  const std::vector<vec<2>> nodes{{0, 0}, {1, 0}, {0, 1}};
  const std::vector<std::array<bpcm::index, 3>> cells{{0, 1, 2}};
  const auto facets = free_facets<2>(nodes, cells);
  REQUIRE(facets.size() == 3);
  const auto out = contacts_of<2>(nodes, facets, {-0.3, -0.4}, 1.0);
  REQUIRE(out.size() == 1);
  CHECK(out[0].hit.kind == feature_kind::point);
  CHECK(out[0].nodes[0] == 0);
  CHECK(out[0].hit.gap == Approx(-0.5));
  // Next to the bottom edge, the big particle also reaches vertex 0 through the left edge:
  // that vertex is a sub-feature of the closer bottom edge, so it is dropped.
  const auto side = contacts_of<2>(nodes, facets, {0.5, -0.2}, 1.0);
  REQUIRE(side.size() == 1);
  CHECK(side[0].hit.kind == feature_kind::edge);
  CHECK(side[0].hit.gap == Approx(-0.8));
  CHECK(side[0].nodes[0] + side[0].nodes[1] == 1);  // nodes 0 and 1
}

TEST_CASE("convex corner shared by two cells: one contact") {
  const auto m = structured_rectangle({0, 0}, {1, 1}, 1, 1);
  const auto facets = free_facets<2>(m.nodes, m.cells);
  // Node 0 = (0, 0) belongs to both triangles; its two free edges are in different cells.
  int cells_at_origin = 0;
  for (const auto& c : m.cells) cells_at_origin += std::count(c.begin(), c.end(), 0);
  REQUIRE(cells_at_origin == 2);
  const auto out = contacts_of<2>(m.nodes, facets, {-0.3, -0.4}, 1.0);
  REQUIRE(out.size() == 1);
  CHECK(out[0].hit.kind == feature_kind::point);
  CHECK(out[0].nodes[0] == 0);
}

TEST_CASE("concave corner: one contact per facet touched") {
  // L-shaped block: a 2 x 2 square without its top-right quad; reflex corner at (1, 1).
  const auto m = structured_rectangle({0, 0}, {2, 2}, 2, 2);
  std::vector<char> alive(m.cells.size(), 1);
  alive[6] = alive[7] = 0;  // the two triangles of quad (1, 1)
  const auto facets = free_facets<2>(m.nodes, m.cells, &alive);
  const auto out = contacts_of<2>(m.nodes, facets, {1.3, 1.3}, 0.5);
  REQUIRE(out.size() == 2);
  CHECK(out[0].cell != out[1].cell);
  for (const auto& c : out) {
    CHECK(c.hit.kind == feature_kind::edge);
    CHECK(c.hit.gap == Approx(-0.2));
  }
  // The normals are the two wall directions, +x and +y.
  CHECK(std::abs(out[0].hit.normal.dot(out[1].hit.normal)) < 1e-12);
}

TEST_CASE("a vertex shared by many cells: one contact") {
  auto m = structured_box({0, 0, 0}, {2, 2, 2}, 2, 2, 2);
  // Lift the centre node of the top face into a convex apex.
  bpcm::index apex = no_index;
  for (bpcm::index n = 0; n < static_cast<bpcm::index>(m.nodes.size()); ++n)
    if ((m.nodes[n] - vec<3>(1, 1, 2)).norm() < 1e-12) apex = n;
  REQUIRE(apex != no_index);
  m.nodes[apex].z() = 2.2;
  const auto facets = free_facets<3>(m.nodes, m.cells);
  std::vector<bpcm::index> cells_at_apex;
  for (const auto& f : facets)
    if (std::find(f.nodes.begin(), f.nodes.end(), apex) != f.nodes.end())
      cells_at_apex.push_back(f.cell);
  std::sort(cells_at_apex.begin(), cells_at_apex.end());
  cells_at_apex.erase(std::unique(cells_at_apex.begin(), cells_at_apex.end()), cells_at_apex.end());
  REQUIRE(cells_at_apex.size() >= 4);
  const auto out = contacts_of<3>(m.nodes, facets, {1, 1, 2.6}, 0.5);
  REQUIRE(out.size() == 1);
  CHECK(out[0].hit.kind == feature_kind::point);
  CHECK(out[0].nodes[0] == apex);
  CHECK(out[0].hit.gap == Approx(-0.1));
  CHECK(out[0].hit.normal.z() == Approx(1.0));
}

TEST_CASE("convex box edge in 3D: one edge contact; flat face over two cells: one face contact") {
  const auto m = structured_box({0, 0, 0}, {1, 1, 1}, 1, 1, 1);
  const auto facets = free_facets<3>(m.nodes, m.cells);
  const auto edge = contacts_of<3>(m.nodes, facets, {0.5, -0.3, 1.4}, 0.6);
  REQUIRE(edge.size() == 1);
  CHECK(edge[0].hit.kind == feature_kind::edge);
  CHECK(edge[0].hit.gap == Approx(0.5 - 0.6));
  CHECK(edge[0].hit.normal.y() == Approx(-0.6));
  CHECK(edge[0].hit.normal.z() == Approx(0.8));
  // Above the top face, large enough to reach the neighbouring triangle across the diagonal.
  const auto face = contacts_of<3>(m.nodes, facets, {0.3, 0.6, 1.2}, 0.5);
  REQUIRE(face.size() == 1);
  CHECK(face[0].hit.kind == feature_kind::face);
  CHECK(face[0].hit.gap == Approx(-0.3));
  double wsum = 0.0;
  vec<3> p = vec<3>::Zero();
  for (int k = 0; k < 3; ++k) {
    wsum += face[0].hit.weights[k];
    p += face[0].hit.weights[k] * m.nodes[face[0].nodes[k]];  // weights match global nodes
  }
  CHECK(wsum == Approx(1.0));
  CHECK((p - vec<3>(0.3, 0.6, 1.0)).norm() < 1e-12);
}

TEST_CASE("a particle behind a facet gets no contact from it; one contact per cell") {
  const std::vector<vec<2>> nodes{{0, 0}, {4, 0}, {0, 4}};
  const std::vector<std::array<bpcm::index, 3>> cells{{0, 1, 2}};
  const auto facets = free_facets<2>(nodes, cells);
  CHECK(contacts_of<2>(nodes, facets, {1.0, 0.2}, 0.5).empty());  // inside, near the bottom
  // A flat tet under a big particle: the face is closest; the apex below is reached too but
  // belongs to the same block.
  const std::vector<vec<3>> tn{{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0.5, 0.5, -0.3}};
  const std::vector<std::array<bpcm::index, 4>> tc{{0, 2, 1, 3}};
  const auto tf = free_facets<3>(tn, tc);
  const auto out = contacts_of<3>(tn, tf, {0.5, 0.5, 0.2}, 1.0);
  REQUIRE(out.size() == 1);
  CHECK(out[0].hit.kind == feature_kind::face);
  CHECK(out[0].hit.gap == Approx(-0.8));
  CHECK(out[0].hit.normal.z() == Approx(1.0));
}

TEST_CASE("particle-block contacts in work slices equal those found one particle at a time") {
  // A long bed of 800 triangles under a row of 4,000 overlapping discs: about 12,000
  // particle-facet candidates, so several slices of particle_block_slice run on the threads.
  const auto m = structured_rectangle({0, 0}, {400, 1}, 400, 1);
  const auto facets = free_facets<2>(m.nodes, m.cells);
  std::vector<vec<2>> centres;
  std::vector<double> radii;
  for (int i = 0; i < 4000; ++i) {
    centres.push_back({0.05 + 0.1 * i, 1.5 + 0.05 * std::sin(0.37 * i)});
    radii.push_back(0.6);
  }
  std::vector<aabb<2>> boxes;
  facet_boxes<2>(m.nodes, facets, boxes);
  candidate_pairs<2> cand;
  pocm{}.find(centres, radii, boxes, 0.0, cand);
  REQUIRE(cand.particle_facet.size() > 3 * particle_block_slice);
#if defined(_OPENMP)
  const int threads_before = omp_get_max_threads();
#endif
  const auto run = [&](int threads) {
#if defined(_OPENMP)
    omp_set_num_threads(threads);
#else
    (void)threads;
#endif
    std::vector<particle_block_contact<2>> out;
    particle_block_contacts<2>(centres, radii, m.nodes, facets, cand.particle_facet, 0.0, out);
    return out;
  };
  const auto one = run(1), two = run(2);
#if defined(_OPENMP)
  omp_set_num_threads(threads_before);
#endif
  std::vector<particle_block_contact<2>> each;
  for (std::size_t i = 0; i < centres.size(); ++i)
    for (const auto& c : contacts_of<2>(m.nodes, facets, centres[i], radii[i])) {
      each.push_back(c);
      each.back().particle = static_cast<bpcm::index>(i);
    }
  const auto same = [](const auto& a, const auto& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
      if (a[i].particle != b[i].particle || a[i].facet != b[i].facet ||
          a[i].hit.gap != b[i].hit.gap || a[i].nodes != b[i].nodes)
        return false;
    return true;
  };
  CHECK(each.size() >= centres.size());  // every disc touches the bed's top
  CHECK(same(one, each));
  CHECK(same(two, each));
}
