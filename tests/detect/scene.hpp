#pragma once
// Random detection scenes shared by the detect tests: particles (uniform, clustered, wide radius
// ratio) around a perturbed structured block mesh, and helpers that run a broad phase plus the
// narrow phase and compare contact sets field by field.

#include <bpcm/detect.hpp>
#include <bpcm/mesh/structured.hpp>
#include <functional>
#include <random>
#include <string>
#include <vector>

namespace scene {

template <int D>
struct scene {
  std::vector<bpcm::vec<D>> centres;
  std::vector<double> radii;
  bpcm::simplex_mesh<D> mesh;
  std::vector<bpcm::facet<D>> facets;
};

enum class layout { uniform, clustered, wide_ratio, corner };

/// A block mesh of the unit square/cube scaled by `size`, interior nodes perturbed by up to
/// `jitter` of a cell (the boundary stays convex-or-flat only if jitter is 0).
template <int D>
bpcm::simplex_mesh<D> block_mesh(double size, int cells, double jitter, std::mt19937_64& rng) {
  bpcm::simplex_mesh<D> m;
  if constexpr (D == 2)
    m = bpcm::structured_rectangle({0, 0}, {size, size}, cells, cells);
  else
    m = bpcm::structured_box({0, 0, 0}, {size, size, size}, cells, cells, cells);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double h = size / cells;
  for (auto& x : m.nodes)
    for (int k = 0; k < D; ++k) x[k] += jitter * h * u(rng);
  return m;
}

/// Particles in [−size/2, 1.5 size]^D around (and inside) the block, radius scale r0.
template <int D>
scene<D> make(layout kind, int particles, int cells, double r0, unsigned seed) {
  std::mt19937_64 rng(seed);
  scene<D> s;
  const double size = 10.0;
  s.mesh = block_mesh<D>(size, cells, 0.2, rng);
  s.facets = bpcm::free_facets<D>(s.mesh.nodes, s.mesh.cells);
  // `corner`: particles over one corner of the block only, so that most facet boxes reach out
  // of the particle region (the broad phase clips them) or lie wholly outside it.
  std::uniform_real_distribution<double> u(-0.5 * size,
                                           kind == layout::corner ? 0.35 * size : 1.5 * size);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<bpcm::vec<D>> cluster_centres;
  for (int c = 0; c < 4; ++c) {
    bpcm::vec<D> x;
    for (int k = 0; k < D; ++k) x[k] = u(rng);
    cluster_centres.push_back(x);
  }
  cluster_centres[0] = bpcm::vec<D>::Zero();  // one cluster on a block corner
  for (int i = 0; i < particles; ++i) {
    bpcm::vec<D> x;
    double r = r0 * (0.8 + 0.4 * unit(rng));
    if (kind == layout::clustered) {
      const auto& c = cluster_centres[static_cast<std::size_t>(i) % cluster_centres.size()];
      for (int k = 0; k < D; ++k) x[k] = c[k] + 4.0 * r0 * g(rng);
    } else {
      for (int k = 0; k < D; ++k) x[k] = u(rng);
    }
    if (kind == layout::wide_ratio) r = r0 * std::pow(10.0, unit(rng));  // 1:10, log-uniform
    s.centres.push_back(x);
    s.radii.push_back(r);
  }
  if (kind == layout::clustered) {  // a few particles far away: the grid must be hashed
    bpcm::vec<D> far = bpcm::vec<D>::Constant(1.0e6);
    s.centres.push_back(far);
    s.radii.push_back(r0);
    far[0] += 1.5 * r0;
    s.centres.push_back(far);
    s.radii.push_back(r0);
  }
  return s;
}

template <int D>
struct detection {
  bpcm::candidate_pairs<D> candidates;
  std::vector<bpcm::particle_block_contact<D>> blocks;
  std::vector<bpcm::particle_pair_contact<D>> pairs;
};

template <int D, class Broad>
detection<D> detect(Broad& broad, const scene<D>& s, double tol, double margin) {
  detection<D> d;
  std::vector<bpcm::aabb<D>> boxes;
  bpcm::facet_boxes<D>(s.mesh.nodes, s.facets, boxes);
  broad.find(s.centres, s.radii, boxes, margin, d.candidates);
  bpcm::particle_block_contacts<D>(s.centres, s.radii, s.mesh.nodes, s.facets,
                                   d.candidates.particle_facet, tol, d.blocks);
  bpcm::particle_pair_contacts<D>(s.centres, s.radii, d.candidates.particle_particle, tol, d.pairs);
  return d;
}

template <int D>
bool same(const bpcm::particle_block_contact<D>& a, const bpcm::particle_block_contact<D>& b) {
  return a.particle == b.particle && a.facet == b.facet && a.cell == b.cell && a.nodes == b.nodes &&
         a.hit.normal == b.hit.normal && a.hit.point == b.hit.point && a.hit.gap == b.hit.gap &&
         a.hit.weights == b.hit.weights && a.hit.kind == b.hit.kind &&
         a.hit.node_count == b.hit.node_count && a.hit.local == b.hit.local;
}

template <int D>
bool same(const bpcm::particle_pair_contact<D>& a, const bpcm::particle_pair_contact<D>& b) {
  return a.a == b.a && a.b == b.b && a.hit.normal == b.hit.normal && a.hit.point == b.hit.point &&
         a.hit.gap == b.hit.gap;
}

template <class T>
bool same_lists(const std::vector<T>& a, const std::vector<T>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!same(a[i], b[i])) return false;
  return true;
}

/// The message of the bpcm::error thrown by f, or "" when nothing is thrown.
inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const bpcm::error& e) {
    return e.what();
  }
  return "";
}

}  // namespace scene
