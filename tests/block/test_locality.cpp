// Locality renumbering of block meshes (mesh/locality.hpp): the permutations are bijections,
// cells keep their nodes and orientation, the order does not depend on the input numbering, and
// a block step on the renumbered mesh is the step on the original mesh, renumbered.
#include <doctest/doctest.h>

#include "support.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include "bpcm/block.hpp"
#include "bpcm/law.hpp"
#include "bpcm/mesh.hpp"

namespace {

/// A structured mesh; `refine` multiplies the cell count per axis.
template <int D>
bpcm::simplex_mesh<D> test_mesh(int refine = 1) {
  if constexpr (D == 2) {
    return bpcm::structured_rectangle({0.0, 0.0}, {1.0, 2.0}, 16 * refine, 24 * refine);
  } else {
    return bpcm::structured_box({0.0, 0.0, 0.0}, {1.0, 1.0, 2.0}, 4 * refine, 5 * refine,
                                6 * refine);
  }
}

std::vector<bpcm::index> random_order(std::size_t n, unsigned seed) {
  std::vector<bpcm::index> order(n);
  std::iota(order.begin(), order.end(), bpcm::index{0});
  std::mt19937_64 rng(seed);
  std::shuffle(order.begin(), order.end(), rng);
  return order;
}

/// The mesh with its nodes and cells in random order (local node order kept).
template <int D>
bpcm::simplex_mesh<D> shuffled(const bpcm::simplex_mesh<D>& m, unsigned seed,
                               bpcm::mesh_permutation* applied = nullptr) {
  auto p = bpcm::make_mesh_permutation(random_order(m.nodes.size(), seed),
                                       random_order(m.cells.size(), seed + 1));
  auto out = bpcm::permuted(m, p);
  if (applied) *applied = p;
  return out;
}

template <int D>
double signed_measure(const bpcm::simplex_mesh<D>& m, bpcm::index c) {
  using E = std::conditional_t<D == 2, bpcm::tri3, bpcm::tet4>;
  typename E::coordinates x;
  for (int k = 0; k <= D; ++k) x[k] = m.nodes[m.cells[c][k]];
  return E::signed_measure(x);
}

/// Mean over cells of (largest − smallest node id): how far apart in memory a cell's nodes are.
template <int D>
double mean_node_spread(const bpcm::simplex_mesh<D>& m) {
  double sum = 0.0;
  for (const auto& c : m.cells)
    sum += static_cast<double>(*std::max_element(c.begin(), c.end()) -
                               *std::min_element(c.begin(), c.end()));
  return sum / static_cast<double>(m.cells.size());
}

template <int D>
void check_renumbering(bpcm::cell_order_key key) {
  const auto original = test_mesh<D>(2);
  const auto mesh = shuffled(original, 7);
  const auto p = bpcm::locality_permutation(mesh, key);
  const auto out = bpcm::permuted(mesh, p);
  const auto n = static_cast<bpcm::index>(mesh.nodes.size());
  const auto cells = static_cast<bpcm::index>(mesh.cells.size());
  REQUIRE(out.nodes.size() == mesh.nodes.size());
  REQUIRE(out.cells.size() == mesh.cells.size());

  // Bijections, each the inverse of the other.
  auto sorted_nodes = p.node_order;
  std::sort(sorted_nodes.begin(), sorted_nodes.end());
  auto sorted_cells = p.cell_order;
  std::sort(sorted_cells.begin(), sorted_cells.end());
  for (bpcm::index i = 0; i < n; ++i) {
    CHECK(sorted_nodes[i] == i);
    CHECK(p.new_node[p.node_order[i]] == i);
    CHECK(out.nodes[i] == mesh.nodes[p.node_order[i]]);
  }
  for (bpcm::index c = 0; c < cells; ++c) {
    CHECK(sorted_cells[c] == c);
    CHECK(p.new_cell[p.cell_order[c]] == c);
  }
  // Every cell keeps its nodes in its local order, hence its exact signed measure.
  for (bpcm::index c = 0; c < cells; ++c) {
    const auto& old_cell = mesh.cells[p.cell_order[c]];
    for (int k = 0; k <= D; ++k) CHECK(out.cells[c][k] == p.node(old_cell[k]));
    const double v = signed_measure(out, c);
    CHECK(v > 0.0);
    CHECK(v == signed_measure(mesh, p.cell_order[c]));
  }
  // The renumbered cells' nodes are close in memory, about as close as in the row-by-row order of
  // the structured mesh (Morton order has occasional long jumps where the curve crosses a
  // coarse cell boundary); the shuffled ones are spread over the whole mesh.
  MESSAGE("mean node-id spread per cell: structured ", mean_node_spread(original), ", shuffled ",
          mean_node_spread(mesh), ", renumbered ", mean_node_spread(out));
  CHECK(mean_node_spread(mesh) > 0.2 * static_cast<double>(n));
  CHECK(mean_node_spread(out) < 0.2 * mean_node_spread(mesh));
  CHECK(mean_node_spread(out) < 1.5 * mean_node_spread(original));
  // The order depends on the geometry only: the original and the shuffled mesh renumber to the
  // same mesh (every node and centroid has its own Morton code, every cell its own node set).
  const auto from_original = bpcm::permuted(original, bpcm::locality_permutation(original, key));
  CHECK(from_original.nodes == out.nodes);
  CHECK(from_original.cells == out.cells);
  // A renumbered mesh is left as it is.
  const auto again = bpcm::locality_permutation(out, key);
  for (bpcm::index i = 0; i < n; ++i) CHECK(again.node_order[i] == i);
  for (bpcm::index c = 0; c < cells; ++c) CHECK(again.cell_order[c] == c);
}

/// Largest |a − b| relative to the largest |a| over all entries.
template <class V>
double relative_difference(const std::vector<V>& a, const std::vector<V>& b,
                           const std::vector<bpcm::index>& a_to_b) {
  double diff = 0.0, scale = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    diff = std::max(diff, (a[i] - b[a_to_b[i]]).cwiseAbs().maxCoeff());
    scale = std::max(scale, a[i].cwiseAbs().maxCoeff());
  }
  return scale > 0.0 ? diff / scale : diff;
}

/// Runs the same block problem on the structured mesh and on its shuffled-then-renumbered copy
/// and compares node by node: fixed base, gravity, a non-uniform initial velocity field, so that
/// every element has its own stress.
template <class E, class Law>
void check_same_step(const typename Law::params& params,
                     bpcm::cell_order_key key = bpcm::cell_order_key::smallest_node) {
  constexpr int D = E::dim;
  const auto original = test_mesh<D>();
  bpcm::mesh_permutation shuffle;
  auto mesh = shuffled(original, 11, &shuffle);
  const auto locality = bpcm::reorder_for_locality(mesh, key);
  // Where each original node and cell ended up.
  std::vector<bpcm::index> node_map(original.nodes.size()), cell_map(original.cells.size());
  for (std::size_t i = 0; i < node_map.size(); ++i)
    node_map[i] = locality.node(shuffle.node(static_cast<bpcm::index>(i)));
  for (std::size_t c = 0; c < cell_map.size(); ++c)
    cell_map[c] = locality.cell(shuffle.cell(static_cast<bpcm::index>(c)));

  auto make = [&](const bpcm::simplex_mesh<D>& m) {
    bpcm::block_system<E, Law> sys;
    sys.add_body(m, {2500.0, params});
    sys.gravity[D - 1] = -9.81;
    for (bpcm::index i = 0; i < sys.nodes.size(); ++i) {
      const bpcm::vec<D> x = sys.nodes.x[i];
      for (int k = 0; k < D; ++k)
        sys.nodes.v[i][k] = 1e-2 * std::sin(3.0 * x[k] + 2.0 * x[(k + 1) % D] + k);
      if (x[D - 1] < 1e-9) sys.nodes.prescribe(i);
    }
    return sys;
  };
  auto a = make(original);
  auto b = make(mesh);
  const double dt = 0.5 * a.critical_time_step();
  CHECK(b.critical_time_step() == a.critical_time_step());
  for (int s = 0; s < 30; ++s) {
    a.step(dt);
    b.step(dt);
  }
  CHECK(relative_difference(a.nodes.f, b.nodes.f, node_map) < 1e-12);
  CHECK(relative_difference(a.nodes.v, b.nodes.v, node_map) < 1e-12);
  auto displacement = [](const auto& nodes) {
    std::vector<bpcm::vec<D>> u(nodes.x.size());
    for (std::size_t i = 0; i < u.size(); ++i) u[i] = nodes.x[i] - nodes.x0[i];
    return u;
  };
  CHECK(relative_difference(displacement(a.nodes), displacement(b.nodes), node_map) < 1e-12);
  std::vector<bpcm::voigt> sa(a.elements.stress), sb(b.elements.stress);
  CHECK(relative_difference(sa, sb, cell_map) < 1e-12);
  // The step did real work: forces and stresses are far from zero and not uniform.
  double fmax = 0.0;
  for (const auto& f : a.nodes.f) fmax = std::max(fmax, f.norm());
  CHECK(fmax > 1.0);
  CHECK((sa.front() - sa.back()).norm() > 1e-3 * sa.front().norm());
  if constexpr (std::is_same_v<Law, bpcm::mohr_coulomb_softening>) {
    // The plastic branch ran too, on the same elements in both numberings.
    int yielded = 0;
    for (std::size_t c = 0; c < cell_map.size(); ++c) {
      const auto& sa_c = a.elements.state[c];
      const auto& sb_c = b.elements.state[cell_map[c]];
      if (sa_c.kappa_s > 0.0 || sa_c.kappa_t > 0.0) ++yielded;
      CHECK((sa_c.kappa_s > 0.0) == (sb_c.kappa_s > 0.0));
      CHECK((sa_c.kappa_t > 0.0) == (sb_c.kappa_t > 0.0));
    }
    MESSAGE(yielded, " of ", cell_map.size(), " elements yielded");
    CHECK(yielded > 0);
  }
}

bpcm::linear_elastic::params elastic() {
  return bpcm::linear_elastic::params{bpcm::elastic_moduli::from_young_poisson(1e9, 0.25)};
}

using bpcm::test::message_of;

}  // namespace

TEST_CASE("locality renumbering of tri3 meshes: bijection, cells kept, geometry-only order") {
  check_renumbering<2>(bpcm::cell_order_key::centroid);
  check_renumbering<2>(bpcm::cell_order_key::smallest_node);
}

TEST_CASE("locality renumbering of tet4 meshes: bijection, cells kept, geometry-only order") {
  check_renumbering<3>(bpcm::cell_order_key::centroid);
  check_renumbering<3>(bpcm::cell_order_key::smallest_node);
}

TEST_CASE("renumbering carries the caller's ids: regions, boundary sets, per-node data") {
  auto mesh = test_mesh<2>();
  mesh.cell_region.resize(mesh.cells.size());
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) mesh.cell_region[c] = static_cast<int>(c);
  const auto original = mesh;
  std::vector<bpcm::index> base;
  for (bpcm::index i = 0; i < static_cast<bpcm::index>(mesh.nodes.size()); ++i)
    if (mesh.nodes[i].y() == 0.0) base.push_back(i);
  const auto p = bpcm::reorder_for_locality(mesh);
  for (std::size_t c = 0; c < mesh.cells.size(); ++c)
    CHECK(mesh.cell_region[c] == static_cast<int>(p.cell_order[c]));
  for (bpcm::index i : p.nodes(base)) CHECK(mesh.nodes[i].y() == 0.0);
  const auto moved = p.node_data(original.nodes);
  CHECK(moved == mesh.nodes);
  CHECK(p.cell(0) == p.new_cell[0]);
}

TEST_CASE("a block step on the renumbered tri3 mesh is the original step, renumbered") {
  check_same_step<bpcm::tri3, bpcm::linear_elastic>(elastic());
  check_same_step<bpcm::tri3, bpcm::linear_elastic>(elastic(), bpcm::cell_order_key::centroid);
  bpcm::mohr_coulomb_softening::properties mc;
  mc.elastic = bpcm::elastic_moduli::from_young_poisson(1e9, 0.25);
  mc.cohesion = 1e4;  // low enough for the initial velocity field to yield some elements
  mc.tension = 5e3;
  mc.friction_deg = 35;
  mc.dilation_deg = 5;
  check_same_step<bpcm::tri3, bpcm::mohr_coulomb_softening>(
      bpcm::mohr_coulomb_softening::params(mc));
}

TEST_CASE("a block step on the renumbered tet4 mesh is the original step, renumbered") {
  check_same_step<bpcm::tet4, bpcm::linear_elastic>(elastic());
  check_same_step<bpcm::tet4, bpcm::linear_elastic>(elastic(), bpcm::cell_order_key::centroid);
}

TEST_CASE("locality renumbering rejects bad meshes and bad permutations") {
  auto mesh = test_mesh<2>();
  auto bad = mesh;
  bad.cells[5][1] = 9999;
  CHECK(message_of([&] { (void)bpcm::locality_permutation(bad); }) ==
        "bpcm: locality_permutation: cell 5 refers to node 9999 but the mesh has 425 nodes");
  bad.cells[5][1] = -1;
  CHECK(message_of([&] { (void)bpcm::permuted(bad, bpcm::locality_permutation(mesh)); }) ==
        "bpcm: permuted: cell 5 refers to node -1 but the mesh has 425 nodes");
  bad = mesh;
  bad.nodes[3].x() = std::nan("");
  CHECK(message_of([&] {
          (void)bpcm::locality_permutation(bad);
        }).starts_with("bpcm: locality_permutation: node 3 has a non-finite position"));
  bad = mesh;
  bad.cell_region.assign(3, 1);
  CHECK(message_of([&] { (void)bpcm::locality_permutation(bad); }) ==
        "bpcm: locality_permutation: cell_region has 3 entries for 768 cells");

  CHECK(message_of([] {
          (void)bpcm::make_mesh_permutation({0, 2, 2}, {0});
        }) == "bpcm: mesh_permutation: node 2 appears twice (as new nodes 1 and 2)");
  CHECK(message_of([] {
          (void)bpcm::make_mesh_permutation({0, 1}, {1, 3});
        }) == "bpcm: mesh_permutation: new cell 1 comes from cell 3, out of range (2 cells)");
  const auto small = bpcm::make_mesh_permutation({1, 0}, {0});
  CHECK(message_of([&] { (void)bpcm::permuted(mesh, small); }) ==
        "bpcm: permuted: the permutation is for 2 nodes and 1 cells, the mesh has 425 and 768");
  CHECK(message_of([&] { (void)small.node(2); }) ==
        "bpcm: mesh_permutation: node 2 is out of range (the mesh has 2 nodes)");
  CHECK(message_of([&] { (void)small.cell(-1); }) ==
        "bpcm: mesh_permutation: cell -1 is out of range (the mesh has 1 cells)");
  CHECK(message_of([&] {
          (void)small.cell_data(std::vector<int>{1, 2});
        }) == "bpcm: mesh_permutation: cell data has 2 entries for 1 cells");
  bpcm::mesh_permutation no_inverse;
  no_inverse.node_order.resize(mesh.nodes.size());
  no_inverse.cell_order.resize(mesh.cells.size());
  CHECK(message_of([&] { (void)bpcm::permuted(mesh, no_inverse); }) ==
        "bpcm: permuted: the permutation has no inverse (build it with make_mesh_permutation)");
}
