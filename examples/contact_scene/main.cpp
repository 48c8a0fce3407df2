// contact_scene: random particles over a perturbed structured block mesh, contacts found with
// POCM + the narrow phase (paper §2, Eqs. 1–10), checked against the brute-force broad phase,
// written as CSV and legacy VTK so that a person can look at them.
//
//   contact_scene [--out DIR] [--dim 2|3] [--particles N] [--seed S]
//
// Output in DIR: contacts.csv (one particle–block contact per row), pairs.csv (particle–particle
// contacts), particles.vtk (centres with radius), facets.vtk (free facets of the block), and a
// summary on stdout: contact counts by feature kind and the time of each stage.
#include <array>
#include <bpcm/detect.hpp>
#include <bpcm/mesh/structured.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "cli.hpp"

namespace {

struct options {
  std::filesystem::path out = "out/contact_scene";
  int dim = 2;
  int particles = 3000;
  unsigned seed = 1;
};

options parse(int argc, char** argv) {
  options o;
  examples::command_line c("contact_scene",
                           "contact_scene [--out DIR] [--dim 2|3] [--particles N] [--seed S]");
  c.option("--out", [&](const std::string& v) { o.out = v; });
  c.option("--dim",
           [&](const std::string& v) { o.dim = static_cast<int>(c.integer("--dim", v, 2, 3)); });
  c.option("--particles", [&](const std::string& v) {
    o.particles = static_cast<int>(c.integer("--particles", v, 1, 100000000));
  });
  c.option("--seed", [&](const std::string& v) {
    o.seed = static_cast<unsigned>(c.integer("--seed", v, 0, 4294967295LL));
  });
  c.parse(argc, argv);
  return o;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

template <int D>
bool same(const bpcm::particle_block_contact<D>& a, const bpcm::particle_block_contact<D>& b) {
  return a.particle == b.particle && a.facet == b.facet && a.cell == b.cell && a.nodes == b.nodes &&
         a.hit.gap == b.hit.gap && a.hit.normal == b.hit.normal && a.hit.weights == b.hit.weights &&
         a.hit.kind == b.hit.kind;
}

template <int D>
int run(const options& o) {
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  // The block: 10 m wide, 4 m high (and 10 m deep in 3D), cells of about the particle size,
  // interior and surface nodes jittered so that the surface has convex and concave corners.
  bpcm::simplex_mesh<D> mesh;
  if constexpr (D == 2) {
    mesh = bpcm::structured_rectangle({0, 0}, {10, 4}, 25, 10);
  } else {
    mesh = bpcm::structured_box({0, 0, 0}, {10, 10, 4}, 10, 10, 4);
  }
  const double cell = D == 2 ? 0.4 : 1.0;
  for (auto& x : mesh.nodes)
    for (int k = 0; k < D; ++k) x[k] += 0.2 * cell * (2.0 * unit(rng) - 1.0);
  const auto facets = bpcm::free_facets<D>(mesh.nodes, mesh.cells);
  // Particles in a column standing on the top surface (z = 4 m, slightly overlapping it),
  // radius 0.1–0.2 m (2D) or 0.25–0.5 m (3D), at a solid fraction of about 0.4; the column
  // is as tall as the particle count needs.
  const double r0 = D == 2 ? 0.1 : 0.25;
  std::vector<bpcm::vec<D>> centres;
  std::vector<double> radii;
  double solid = 0.0;
  for (int i = 0; i < o.particles; ++i) {
    radii.push_back(r0 * (1.0 + unit(rng)));
    solid += bpcm::dimension<D>::ball_volume(radii.back());
  }
  const double width = 11.0;
  const double height = solid / (0.4 * std::pow(width, D - 1));
  for (int i = 0; i < o.particles; ++i) {
    bpcm::vec<D> x;
    for (int k = 0; k < D - 1; ++k) x[k] = -0.5 + width * unit(rng);
    // One particle in ten in a band across the surface, so that every feature kind shows up.
    x[D - 1] = i % 10 == 0 ? 3.8 + 0.5 * unit(rng) : 4.0 + height * unit(rng);
    centres.push_back(x);
  }
  const double tol = 0.0;

  auto t0 = std::chrono::steady_clock::now();
  std::vector<bpcm::aabb<D>> boxes;
  bpcm::facet_boxes<D>(mesh.nodes, facets, boxes);
  bpcm::pocm broad;
  bpcm::candidate_pairs<D> cand;
  broad.find(centres, radii, boxes, tol, cand);
  const double t_broad = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  std::vector<bpcm::particle_block_contact<D>> blocks;
  std::vector<bpcm::particle_pair_contact<D>> pairs;
  bpcm::particle_block_contacts<D>(centres, radii, mesh.nodes, facets, cand.particle_facet, tol,
                                   blocks);
  bpcm::particle_pair_contacts<D>(centres, radii, cand.particle_particle, tol, pairs);
  const double t_narrow = seconds_since(t0);

  // The reference: brute-force candidates, same narrow phase, identical contact set.
  bool checked = false, agree = true;
  double t_brute = 0.0;
  if (o.particles <= 20000) {
    t0 = std::chrono::steady_clock::now();
    bpcm::candidate_pairs<D> ref;
    bpcm::brute_force{}.find(centres, radii, boxes, tol, ref);
    t_brute = seconds_since(t0);
    std::vector<bpcm::particle_block_contact<D>> ref_blocks;
    bpcm::particle_block_contacts<D>(centres, radii, mesh.nodes, facets, ref.particle_facet, tol,
                                     ref_blocks);
    agree = ref == cand && ref_blocks.size() == blocks.size();
    for (std::size_t i = 0; agree && i < blocks.size(); ++i) agree = same(blocks[i], ref_blocks[i]);
    checked = true;
  }

  std::filesystem::create_directories(o.out);
  {
    std::ofstream csv(o.out / "contacts.csv");
    csv.precision(10);
    csv << "particle,facet,cell,kind,gap";
    for (int k = 0; k < D; ++k)
      csv << ",n"
          << "xyz"[k];
    csv << ",w0,w1,w2,node0,node1,node2\n";
    static constexpr const char* kind_name[] = {"point", "edge", "face"};
    for (const auto& c : blocks) {
      csv << c.particle << ',' << c.facet << ',' << c.cell << ','
          << kind_name[static_cast<int>(c.hit.kind)] << ',' << c.hit.gap;
      for (int k = 0; k < D; ++k) csv << ',' << c.hit.normal[k];
      for (double w : c.hit.weights) csv << ',' << w;
      for (bpcm::index n : c.nodes) csv << ',' << n;
      csv << '\n';
    }
  }
  {
    std::ofstream csv(o.out / "pairs.csv");
    csv.precision(10);
    csv << "a,b,gap\n";
    for (const auto& p : pairs) csv << p.a << ',' << p.b << ',' << p.hit.gap << '\n';
  }
  auto point3 = [](const bpcm::vec<D>& x) {
    return std::to_string(x[0]) + ' ' + std::to_string(x[1]) + ' ' +
           std::to_string(D == 3 ? x[D - 1] : 0.0);
  };
  {
    std::ofstream vtk(o.out / "particles.vtk");
    vtk << "# vtk DataFile Version 3.0\nbpcm contact_scene particles\nASCII\n"
        << "DATASET POLYDATA\nPOINTS " << centres.size() << " double\n";
    for (const auto& x : centres) vtk << point3(x) << '\n';
    vtk << "VERTICES " << centres.size() << ' ' << 2 * centres.size() << '\n';
    for (std::size_t i = 0; i < centres.size(); ++i) vtk << "1 " << i << '\n';
    std::vector<int> touching(centres.size(), 0);
    for (const auto& c : blocks) ++touching[static_cast<std::size_t>(c.particle)];
    vtk << "POINT_DATA " << centres.size() << "\nSCALARS radius double 1\nLOOKUP_TABLE default\n";
    for (double r : radii) vtk << r << '\n';
    vtk << "SCALARS block_contacts int 1\nLOOKUP_TABLE default\n";
    for (int t : touching) vtk << t << '\n';
  }
  {
    std::ofstream vtk(o.out / "facets.vtk");
    vtk << "# vtk DataFile Version 3.0\nbpcm contact_scene free facets\nASCII\n"
        << "DATASET POLYDATA\nPOINTS " << mesh.nodes.size() << " double\n";
    for (const auto& x : mesh.nodes) vtk << point3(x) << '\n';
    vtk << (D == 2 ? "LINES " : "POLYGONS ") << facets.size() << ' ' << (D + 1) * facets.size()
        << '\n';
    for (const auto& f : facets) {
      vtk << D;
      for (bpcm::index n : f.nodes) vtk << ' ' << n;
      vtk << '\n';
    }
    vtk << "CELL_DATA " << facets.size() << "\nSCALARS cell int 1\nLOOKUP_TABLE default\n";
    for (const auto& f : facets) vtk << f.cell << '\n';
  }

  std::array<int, 3> kinds{0, 0, 0};
  for (const auto& c : blocks) ++kinds[static_cast<int>(c.hit.kind)];
  std::printf("contact_scene: %dD, %d particles, %zu block cells, %zu free facets, seed %u\n", D,
              o.particles, mesh.cells.size(), facets.size(), o.seed);
  std::printf("  candidates: %zu particle-particle, %zu particle-facet (cell size %.3g m, %s)\n",
              cand.particle_particle.size(), cand.particle_facet.size(), broad.last().cell_size,
              broad.last().hashed ? "hashed grid" : "dense grid");
  std::printf(
      "  contacts: %zu particle-particle, %zu particle-block (point %d, edge %d, face %d)\n",
      pairs.size(), blocks.size(), kinds[0], kinds[1], kinds[2]);
  std::printf("  time: POCM %.3f ms, narrow phase %.3f ms", 1e3 * t_broad, 1e3 * t_narrow);
  if (checked) std::printf(", brute force %.3f ms", 1e3 * t_brute);
  std::printf("\n  brute-force check: %s\n", !checked ? "skipped (more than 20000 particles)"
                                             : agree  ? "identical"
                                                      : "MISMATCH");
  std::printf("  wrote %s/{contacts.csv, pairs.csv, particles.vtk, facets.vtk}\n",
              o.out.string().c_str());
  return agree ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const options o = parse(argc, argv);
    return o.dim == 2 ? run<2>(o) : run<3>(o);
  } catch (const bpcm::error& e) {
    std::cerr << e.what() << '\n';
    return 2;
  }
}
