#pragma once
// A landslide scene from a Gmsh mesh and a materials file, so that a slope drawn in Gmsh runs
// without scene code of its own (docs/examples/gmsh_slope.md). The physical groups of the
// `.msh` (Gmsh 4.1 ASCII, io/gmsh_reader.hpp) say what each part is:
//
//   bed:<material>     cells of a fixed body (held still, never fails)
//   rock:<material>    deformable blocks of strain-softening Mohr–Coulomb rock (seed paper
//                      Eqs. 12–14), one body per connected piece; a failed element is replaced
//                      by particles (random clusters, Eqs. 22–23)
//   soil:<material>    a region packed with bonded particles (particle/packing.hpp); its cells
//                      only outline the region
//   monitor:<name>     a physical point: the displacement of the free block node or particle
//                      nearest to it goes to points.csv
//
// The materials file has one `[name]` section per material and `key = value` lines (SI units,
// angles in degrees; read_materials lists the keys). Everything a bad file or group can get
// wrong is checked before the bodies are built and the soil is packed, and each error names the
// file and the group or line. One template serves 2D (tri3) and 3D (tet4); y is up.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <numeric>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "bpcm/block.hpp"
#include "bpcm/core/error.hpp"
#include "bpcm/detect/pocm.hpp"
#include "bpcm/geometry/region.hpp"
#include "bpcm/io/gmsh_reader.hpp"
#include "bpcm/law.hpp"
#include "bpcm/particle/packing.hpp"
#include "bpcm/solve/model.hpp"
#include "landslide_common.hpp"

namespace gmsh_scene {

template <int D>
using config = landslide::breaking_rock_config<D>;
template <int D>
using model = bpcm::model<config<D>>;

/// One `[name]` section of the materials file. A block material (bed, rock) uses the first
/// group of keys for its Mohr–Coulomb law (Eqs. 12–14) and `interface_friction` for its
/// contacts; a soil material uses cohesion, tension and friction for its particles' bonds and
/// contacts (Eqs. 15–21) and the packing keys.
struct material {
  std::string name;
  double density = 0.0;                      ///< ρ (kg/m³), required
  double young = 0.0;                        ///< E (Pa), required
  double poisson = 0.25;                     ///< ν
  double cohesion = 0.0;                     ///< c (Pa)
  double tension = 0.0;                      ///< σt (Pa)
  double friction = 30.0;                    ///< φ (degrees)
  double dilation = 0.0;                     ///< ψ (degrees, blocks)
  double ultimate_shear_strain = 0.01;       ///< ε_u^s of Eq. 14 (blocks)
  double ultimate_tensile_strain = 1e-3;     ///< ε_u^t of Eq. 14 (blocks)
  std::optional<double> interface_friction;  ///< φ of a block's contacts (default: friction)
  double restitution = 0.5;                  ///< normal coefficient of restitution of contacts
  double damping_ratio = landslide::element_damping_ratio;  ///< ξ of block elements
  double radius_min = 0.0, radius_max = 0.0;  ///< soil particle radii (m), required for soil
  double porosity = 0.2;                      ///< of the soil packing
  int line = 0;                               ///< where the section starts (for errors)
};

struct materials {
  std::string source;  ///< the file, for errors
  std::vector<material> list;
  const material& get(const std::string& name, const std::string& needed_by) const {
    for (const auto& m : list)
      if (m.name == name) return m;
    std::string known;
    for (const auto& m : list) known += (known.empty() ? "" : ", ") + m.name;
    bpcm::fail(needed_by, " needs the material '", name, "', which ", source, " does not define",
               known.empty() ? std::string(" (it defines none)") : " (it defines " + known + ")");
  }
};

/// Reads a materials file: `# comments`, `[name]` sections, `key = value` lines.
inline materials read_materials(std::istream& in, const std::string& source) {
  materials out;
  out.source = source;
  std::string text;
  int line = 0;
  auto trim = [](std::string_view s) {
    const auto a = s.find_first_not_of(" \t\r");
    if (a == std::string_view::npos) return std::string();
    const auto b = s.find_last_not_of(" \t\r");
    return std::string(s.substr(a, b - a + 1));
  };
  while (std::getline(in, text)) {
    ++line;
    const std::string s = trim(text.substr(0, text.find('#')));
    if (s.empty()) continue;
    if (s.front() == '[') {
      bpcm::require(s.back() == ']' && s.size() > 2, source, ":", line,
                    ": a section is '[name]', got '", s, "'");
      material m;
      m.name = trim(std::string_view(s).substr(1, s.size() - 2));
      m.line = line;
      for (const auto& other : out.list)
        bpcm::require(other.name != m.name, source, ":", line, ": material '", m.name,
                      "' is defined twice (first at line ", other.line, ")");
      out.list.push_back(m);
      continue;
    }
    const auto eq = s.find('=');
    bpcm::require(eq != std::string::npos, source, ":", line, ": expected 'key = value', got '", s,
                  "'");
    bpcm::require(!out.list.empty(), source, ":", line, ": '", s,
                  "' comes before the first [material] section");
    const std::string key = trim(std::string_view(s).substr(0, eq));
    const std::string value = trim(std::string_view(s).substr(eq + 1));
    double v = 0.0;
    std::size_t used = 0;
    try {
      v = std::stod(value, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    bpcm::require(used == value.size() && used > 0 && std::isfinite(v), source, ":", line, ": ",
                  key, " needs a number, got '", value, "'");
    material& m = out.list.back();
    const std::pair<const char*, double*> keys[] = {
        {"density", &m.density},
        {"young", &m.young},
        {"poisson", &m.poisson},
        {"cohesion", &m.cohesion},
        {"tension", &m.tension},
        {"friction", &m.friction},
        {"dilation", &m.dilation},
        {"ultimate_shear_strain", &m.ultimate_shear_strain},
        {"ultimate_tensile_strain", &m.ultimate_tensile_strain},
        {"restitution", &m.restitution},
        {"damping_ratio", &m.damping_ratio},
        {"radius_min", &m.radius_min},
        {"radius_max", &m.radius_max},
        {"porosity", &m.porosity},
    };
    bool found = false;
    for (const auto& [name, field] : keys)
      if (key == name) *field = v, found = true;
    if (key == "interface_friction") m.interface_friction = v, found = true;
    if (!found) {
      std::string list = "interface_friction";
      for (const auto& k : keys) list += std::string(", ") + k.first;
      bpcm::fail(source, ":", line, ": unknown key '", key, "' (known: ", list, ")");
    }
  }
  return out;
}

inline materials read_materials(const std::string& path) {
  std::ifstream in(path);
  bpcm::require(static_cast<bool>(in), "materials file ", path, ": cannot open for reading");
  return read_materials(in, path);
}

/// The message of a bpcm::error without its "bpcm: " prefix, to quote it in another.
inline std::string reason(const bpcm::error& e) {
  const std::string w = e.what();
  return w.rfind("bpcm: ", 0) == 0 ? w.substr(6) : w;
}

/// What a physical group is, from its name.
struct group {
  enum class kind { bed, rock, soil, monitor };
  kind what = kind::bed;
  std::string name;  ///< the material (bed, rock, soil) or the monitor's label
  int dim = 0, tag = 0;
  std::string full;  ///< the group's name as in the file
};

struct options {
  std::uint64_t seed = 1;
  int particles_per_block = 12;  ///< particles of a replaced rock element (random_cluster)
  /// κ of the block–block penalty springs (k_n = κ E/h, model_settings); a numerical choice.
  double block_penalty = 1.0;
  /// More soil particles than this is an error (a radius given in the wrong unit), raised
  /// before the packing starts; the paper's rock–soil slope has 23,400.
  bpcm::index max_particles = 300'000;
};

struct rock_body {
  std::string material;
  bpcm::index body = 0;
};

struct scene {
  std::string source;               ///< the mesh file
  bpcm::index first_free_node = 0;  ///< bed nodes come first
  std::vector<bpcm::index> bed_bodies;
  std::vector<rock_body> rock_bodies;
  std::vector<landslide::monitor_point> monitors;
  bpcm::index soil_particles = 0;
  double mean_radius = 0.0;  ///< of the soil particles (0 without soil)
  std::size_t bonds = 0;
  std::vector<std::string> contact_materials;  ///< name of each contact material id
};

/// The role of every physical group of `g` by the convention above; errors name the group and
/// `source`.
template <int D>
std::vector<group> classify(const bpcm::gmsh_mesh<D>& g, const std::string& source) {
  std::vector<group> out;
  const std::string usage =
      "bed:<material>, rock:<material> or soil:<material> for surfaces (volumes in 3D), "
      "monitor:<name> for points";
  for (const auto& p : g.physical_names) {
    const auto colon = p.name.find(':');
    const std::string prefix = p.name.substr(0, colon);
    const std::string rest = colon == std::string::npos ? "" : p.name.substr(colon + 1);
    group x;
    x.dim = p.dim;
    x.tag = p.tag;
    x.full = p.name;
    x.name = rest;
    const bool cells = p.dim == D;
    if (cells && prefix == "bed")
      x.what = group::kind::bed;
    else if (cells && prefix == "rock")
      x.what = group::kind::rock;
    else if (cells && prefix == "soil")
      x.what = group::kind::soil;
    else if (p.dim == 0 && prefix == "monitor")
      x.what = group::kind::monitor;
    else
      bpcm::fail(source, ": physical group '", p.name, "' (dimension ", p.dim,
                 ") does not follow the naming convention: ", usage);
    bpcm::require(colon != std::string::npos && !rest.empty(), source, ": physical group '", p.name,
                  "' needs a name after the colon (", usage, ")");
    out.push_back(x);
  }
  // Every cell belongs to a named group, and every group with cells has a name.
  std::set<int> named;
  for (const auto& x : out)
    if (x.dim == D) named.insert(x.tag);
  for (std::size_t c = 0; c < g.mesh.cells.size(); ++c) {
    const int r = g.mesh.region(static_cast<bpcm::index>(c));
    bpcm::require(r != 0, source, ": element ", g.cell_tags[c],
                  " belongs to no physical group (put every surface in one: ", usage, ")");
    bpcm::require(named.count(r), source, ": physical group ", r, " of dimension ", D,
                  " has no name (", usage, ")");
  }
  for (const auto& gr : g.groups)
    bpcm::require(gr.dim == 0 && !gr.name.empty(), source, ": physical group ",
                  gr.name.empty() ? std::to_string(gr.tag) : "'" + gr.name + "'", " of dimension ",
                  gr.dim, " is not part of the convention (", usage, ")");
  return out;
}

/// The cells of region `region` split into connected pieces (cells sharing a node), each as a
/// mesh of its own with its nodes renumbered from 0.
template <int D>
std::vector<bpcm::simplex_mesh<D>> pieces(const bpcm::simplex_mesh<D>& mesh, int region) {
  std::vector<bpcm::index> cells;
  for (bpcm::index c = 0; c < static_cast<bpcm::index>(mesh.cells.size()); ++c)
    if (mesh.region(c) == region) cells.push_back(c);
  // Union–find over the nodes of these cells.
  std::vector<bpcm::index> parent(mesh.nodes.size());
  std::iota(parent.begin(), parent.end(), bpcm::index{0});
  auto root = [&](bpcm::index i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (bpcm::index c : cells)
    for (int k = 1; k <= D; ++k) {
      const bpcm::index a = root(mesh.cells[c][0]), b = root(mesh.cells[c][k]);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  std::map<bpcm::index, std::size_t> piece_of_root;  // ordered by the lowest node: reproducible
  std::vector<bpcm::simplex_mesh<D>> out;
  std::vector<std::map<bpcm::index, bpcm::index>> local;
  for (bpcm::index c : cells) {
    const bpcm::index r = root(mesh.cells[c][0]);
    auto [it, fresh] = piece_of_root.try_emplace(r, out.size());
    if (fresh) out.emplace_back(), local.emplace_back();
    auto& m = out[it->second];
    auto& ids = local[it->second];
    std::array<bpcm::index, D + 1> cell{};
    for (int k = 0; k <= D; ++k) {
      const bpcm::index n = mesh.cells[c][k];
      auto [at, added] = ids.try_emplace(n, static_cast<bpcm::index>(m.nodes.size()));
      if (added) m.nodes.push_back(mesh.nodes[n]);
      cell[k] = at->second;
    }
    m.cells.push_back(cell);
  }
  return out;
}

/// Weaker of two contact materials, field by field: what the contact between blocks of two
/// materials gets (block–block semi-springs, docs/theory.md §5).
inline bpcm::contact_material weaker(const bpcm::contact_material& a,
                                     const bpcm::contact_material& b) {
  bpcm::contact_material w = a;
  w.young = std::min(a.young, b.young);
  w.poisson = std::min(a.poisson, b.poisson);
  w.friction_deg = std::min(a.friction_deg, b.friction_deg);
  w.tensile = std::min(a.tensile, b.tensile);
  w.cohesion = std::min(a.cohesion, b.cohesion);
  w.restitution = std::min(a.restitution, b.restitution);
  return w;
}

/// The uniform radius range [r0, r1] as the packing's parameters: the count whose solid fills
/// (1 − n) of `measure` with radii of mean (r0 + r1)/2 (pack_region then scales the drawn radii
/// to fill it exactly, so they come out close to the range).
template <int D>
bpcm::packing_params packing_for(const material& s, double measure, std::uint64_t seed) {
  const double r0 = s.radius_min, r1 = s.radius_max;
  // E[r^D] of the uniform distribution on [r0, r1].
  const double moment = r1 > r0
                            ? (std::pow(r1, D + 1) - std::pow(r0, D + 1)) / ((D + 1) * (r1 - r0))
                            : std::pow(r0, D);
  const double ball = D == 2 ? std::numbers::pi : 4.0 * std::numbers::pi / 3.0;
  bpcm::packing_params p;
  const double count = std::round((1.0 - s.porosity) * measure / (ball * moment));
  p.count = static_cast<bpcm::index>(
      std::min(count, static_cast<double>(std::numeric_limits<bpcm::index>::max())));
  p.porosity = s.porosity;
  p.radius_cov = (r1 - r0) / (std::sqrt(3.0) * (r1 + r0));
  p.seed = seed;
  return p;
}

/// Builds the scene of `g` (read from `source`) into the empty model `m`: bed bodies (fixed),
/// rock bodies, the packed and bonded soil, the contact table, gravity, the monitors.
template <int D>
scene build(model<D>& m, const bpcm::gmsh_mesh<D>& g, const std::string& source,
            const materials& mats, const options& o = {}) {
  using bpcm::vec;
  scene s;
  s.source = source;
  const std::vector<group> groups = classify(g, source);

  // ---- checks before any long work: materials, their values, the soil's particle count ----
  auto where = [&](const group& x) { return source + ": physical group '" + x.full + "'"; };
  // Contact material ids: one per (soil or block, material) pair in use.
  std::map<std::pair<bool, std::string>, int> contact_id;
  std::vector<bpcm::contact_material> contact;
  std::vector<bool> is_soil;
  auto block_contact = [](const material& x) {
    return bpcm::contact_material{x.young, x.poisson, x.interface_friction.value_or(x.friction),
                                  0.0,     0.0,       x.restitution};
  };
  auto soil_contact = [](const material& x) {
    return bpcm::contact_material{x.young,   x.poisson,  x.friction,
                                  x.tension, x.cohesion, x.restitution};
  };
  bool any_free = false;
  std::vector<bpcm::packing_params> packings(groups.size());
  std::vector<bpcm::simplex_region<D>> regions(groups.size());
  bpcm::index particles = 0;
  for (std::size_t i = 0; i < groups.size(); ++i) {
    const group& x = groups[i];
    if (x.what == group::kind::monitor) {
      const auto& gr = g.group(x.full);
      bpcm::require(gr.nodes.size() == 1, where(x), " holds ", gr.nodes.size(),
                    " points; a monitor is one point");
      continue;
    }
    const material& mat = mats.get(x.name, where(x));
    const std::string what = mats.source + ": [" + mat.name + "] (line " +
                             std::to_string(mat.line) + ", used by '" + x.full + "')";
    bpcm::require(mat.density > 0.0, what, ": density must be > 0 kg/m^3, got ", mat.density);
    bpcm::require(mat.young > 0.0, what, ": young must be > 0 Pa, got ", mat.young);
    bpcm::require(mat.restitution > 0.0 && mat.restitution <= 1.0, what,
                  ": restitution must lie in (0, 1], got ", mat.restitution);
    const bool soil = x.what == group::kind::soil;
    auto [it, fresh] = contact_id.try_emplace({soil, mat.name}, static_cast<int>(contact.size()));
    if (fresh) {
      contact.push_back(soil ? soil_contact(mat) : block_contact(mat));
      contact.back().validate(what.c_str());
      is_soil.push_back(soil);
      s.contact_materials.push_back((soil ? "soil:" : "block:") + mat.name);
    }
    if (x.what == group::kind::rock) {
      any_free = true;
      bpcm::mohr_coulomb_softening::properties p;
      p.elastic = bpcm::elastic_moduli::from_young_poisson(mat.young, mat.poisson);
      p.cohesion = mat.cohesion;
      p.tension = mat.tension;
      p.friction_deg = mat.friction;
      p.dilation_deg = mat.dilation;
      p.ultimate_shear_strain = mat.ultimate_shear_strain;
      p.ultimate_tensile_strain = mat.ultimate_tensile_strain;
      try {
        (void)bpcm::mohr_coulomb_softening::params(p);
      } catch (const bpcm::error& e) {
        bpcm::fail(what, ": ", reason(e));
      }
    }
    if (soil) {
      any_free = true;
      bpcm::require(mat.radius_min > 0.0 && mat.radius_max >= mat.radius_min, what,
                    ": a soil material needs 0 < radius_min <= radius_max, got radius_min = ",
                    mat.radius_min, ", radius_max = ", mat.radius_max);
      bpcm::require(mat.porosity > 0.0 && mat.porosity < 1.0, what,
                    ": porosity must lie in (0, 1), got ", mat.porosity);
      regions[i] = bpcm::simplex_region<D>::of(g.mesh, x.tag);
      packings[i] = packing_for<D>(mat, regions[i].measure(), o.seed + i);
      bpcm::require(packings[i].count >= 1, where(x), ": radii ", mat.radius_min, "–",
                    mat.radius_max, " m are too large for its ", regions[i].measure(),
                    D == 2 ? " m^2" : " m^3", " (not one particle fits)");
      particles += packings[i].count;
      bpcm::require(particles <= o.max_particles, where(x), ": radii ", mat.radius_min, "–",
                    mat.radius_max, " m make ", packings[i].count,
                    " particles, more than the limit of ", o.max_particles, " (radii in metres?)");
    }
  }
  bpcm::require(any_free, source, ": no rock:<material> or soil:<material> group, nothing moves");

  // ---- bodies: the bed first (fixed), then the rocks ----
  auto block_material = [&](const material& mat, bool bed) {
    bpcm::mohr_coulomb_softening::properties p;
    p.elastic = bpcm::elastic_moduli::from_young_poisson(mat.young, mat.poisson);
    p.cohesion = bed ? 1e12 : mat.cohesion;  // a fixed body does not deform, nor may it fail
    p.tension = bed ? 1e12 : mat.tension;
    p.friction_deg = mat.friction;
    p.dilation_deg = bed ? 0.0 : mat.dilation;
    p.ultimate_shear_strain = mat.ultimate_shear_strain;
    p.ultimate_tensile_strain = mat.ultimate_tensile_strain;
    return bpcm::block_material<bpcm::mohr_coulomb_softening>{
        mat.density, bpcm::mohr_coulomb_softening::params(p), bed ? 0.0 : mat.damping_ratio};
  };
  for (const group& x : groups) {
    if (x.what != group::kind::bed) continue;
    const material& mat = mats.get(x.name, where(x));
    for (const auto& piece : pieces(g.mesh, x.tag)) {
      const bpcm::index b =
          m.add_block(piece, block_material(mat, true), contact_id.at({false, mat.name}));
      m.fix_body(b);
      s.bed_bodies.push_back(b);
    }
  }
  s.first_free_node = m.blocks.nodes.size();
  for (const group& x : groups) {
    if (x.what != group::kind::rock) continue;
    const material& mat = mats.get(x.name, where(x));
    for (const auto& piece : pieces(g.mesh, x.tag))
      s.rock_bodies.push_back({mat.name, m.add_block(piece, block_material(mat, false),
                                                     contact_id.at({false, mat.name}))});
  }

  // ---- the contact table: every pair of contact materials ----
  for (std::size_t a = 0; a < contact.size(); ++a)
    for (std::size_t b = a; b < contact.size(); ++b) {
      const int ia = static_cast<int>(a), ib = static_cast<int>(b);
      if (is_soil[a] && is_soil[b])
        m.set_contact(ia, ib,
                      bpcm::brittle_mohr_coulomb::particle_particle(contact[a], contact[b]));
      else if (is_soil[a])
        m.set_contact(ia, ib, bpcm::brittle_mohr_coulomb::particle_block(contact[a], contact[b]));
      else if (is_soil[b])
        m.set_contact(ia, ib, bpcm::brittle_mohr_coulomb::particle_block(contact[b], contact[a]));
      else
        m.set_contact(ia, ib, bpcm::brittle_mohr_coulomb::from(weaker(contact[a], contact[b])));
    }
  vec<D> gravity = vec<D>::Zero();
  gravity[1] = -9.81;
  m.set_gravity(gravity);
  m.settings.block_penalty = o.block_penalty;
  m.generation_params.count = o.particles_per_block;

  // ---- the soil: packed per group, touching neighbours bonded (as the paper's soil, §4.3) ----
  double radius_sum = 0.0;
  for (std::size_t i = 0; i < groups.size(); ++i) {
    const group& x = groups[i];
    if (x.what != group::kind::soil) continue;
    const material& mat = mats.get(x.name, where(x));
    // A random packing can jam (a crowded pocket that the relaxation does not clear before its
    // sweep limit); such a draw is made again from the next seeds, up to four draws, so that a
    // user's region does not fail on one unlucky seed. A porosity that the radii cannot reach
    // fails every draw and is reported.
    std::optional<bpcm::packing<D>> packed;
    for (int draw = 0; !packed; ++draw) {
      bpcm::packing_params p = packings[i];
      p.seed += 1000003ULL * static_cast<std::uint64_t>(draw);
      try {
        packed = bpcm::pack_region<D>(regions[i], p, bpcm::pocm{});
      } catch (const bpcm::error& e) {
        if (draw == 3) bpcm::fail(where(x), ": four packings failed; the last: ", reason(e));
      }
    }
    const auto& pack = *packed;
    const bpcm::index first = m.particles.size();
    const int id = contact_id.at({true, mat.name});
    for (std::size_t k = 0; k < pack.centres.size(); ++k) {
      m.add_particle(pack.centres[k], pack.radii[k], mat.density, id);
      radius_sum += pack.radii[k];
    }
    bpcm::pocm broad;
    for (const auto& [a, b] : pack.touching_pairs(broad, 0.05)) m.bond(first + a, first + b);
    s.soil_particles += static_cast<bpcm::index>(pack.centres.size());
  }
  s.bonds = m.history().size();
  if (s.soil_particles > 0) s.mean_radius = radius_sum / static_cast<double>(s.soil_particles);

  // Verlet skin (speed only, model_settings): a quarter of the smaller of the soil's mean radius
  // and the radius of a particle that replacement makes (an equal share of a rock element).
  double skin_radius = s.mean_radius > 0.0 ? s.mean_radius : std::numeric_limits<double>::max();
  const double ball = D == 2 ? std::numbers::pi : 4.0 * std::numbers::pi / 3.0;
  for (const auto& r : s.rock_bodies) {
    const auto& body = m.blocks.bodies[r.body];
    double volume = 0.0;
    for (auto e = body.first_element; e < body.first_element + body.element_count; ++e)
      volume += m.blocks.elements.volume0[e];
    const double share = volume / static_cast<double>(body.element_count * o.particles_per_block);
    skin_radius = std::min(skin_radius, std::pow(share / ball, 1.0 / D));
  }
  m.settings.verlet_skin = 0.25 * skin_radius;

  // ---- monitors: the nearest free block node or particle ----
  for (const group& x : groups) {
    if (x.what != group::kind::monitor) continue;
    const vec<D> at = g.mesh.nodes[g.group(x.full).nodes.front()];
    landslide::monitor_point best{x.name, -1, false};
    double d = std::numeric_limits<double>::infinity();
    for (bpcm::index n = s.first_free_node; n < m.blocks.nodes.size(); ++n)
      if (const double e = (m.blocks.nodes.x[n] - at).norm(); e < d) d = e, best.node = n;
    for (bpcm::index p = 0; p < m.particles.size(); ++p)
      if (const double e = (m.particles.x[p] - at).norm(); e < d)
        d = e, best.node = p, best.particle = true;
    bpcm::require(best.node >= 0, where(x), ": no free block node or particle to follow");
    s.monitors.push_back(best);
  }
  return s;
}

/// The total mass and the centre of mass of what is free to move (rock nodes and particles).
template <int D>
std::pair<double, bpcm::vec<D>> free_mass_centre(const model<D>& m, bpcm::index first_free_node) {
  double mass = 0.0;
  bpcm::vec<D> moment = bpcm::vec<D>::Zero();
  for (bpcm::index n = first_free_node; n < m.blocks.nodes.size(); ++n) {
    mass += m.blocks.nodes.m[n];
    moment += m.blocks.nodes.m[n] * m.blocks.nodes.x[n];
  }
  for (bpcm::index p = 0; p < m.particles.size(); ++p) {
    mass += m.particles.m[p];
    moment += m.particles.m[p] * m.particles.x[p];
  }
  return {mass, mass > 0.0 ? bpcm::vec<D>(moment / mass) : moment};
}

}  // namespace gmsh_scene
