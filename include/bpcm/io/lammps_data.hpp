#pragma once
/// \file
/// Reader for LAMMPS data files of spheres (`atom_style sphere`, as written by `write_data`), so
/// that the same settled packing runs in bpcm and in the established DEM codes.
///
/// Understood: the header counts `atoms` and `atom types`, the box `xlo xhi`, `ylo yhi`,
/// `zlo zhi` (orthogonal boxes only), and the sections `Atoms` (id type diameter density x y z
/// [ix iy iz]) and `Velocities` (id vx vy vz wx wy wz). Anything else is rejected with the file
/// and line, rather than silently ignored. Atoms are returned in file order with their ids.
/// LAMMPS's `density` is the mass over the sphere's volume (4/3)π r³, in 2D as well: LAMMPS
/// (29 Sep 2021) keeps a sphere's mass for discs and writes m / ((4/3)π r³) even for particles
/// given `set density/disc` (docs/performance.md, "2D race").

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <istream>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "bpcm/core/error.hpp"
#include "bpcm/io/line_reader.hpp"

namespace bpcm {

struct lammps_data {
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
  int atom_types = 0;
  std::vector<long long> id;
  std::vector<int> type;
  std::vector<double> diameter, density;
  std::vector<Eigen::Vector3d> x, v, omega;
  std::vector<std::array<int, 3>> image;

  std::size_t size() const { return id.size(); }
};

namespace detail {
inline bool starts_section(const std::vector<std::string_view>& t) {
  return t.size() >= 1 && t[0].size() > 0 && t[0][0] >= 'A' && t[0][0] <= 'Z';
}
}  // namespace detail

inline lammps_data read_lammps_data(std::istream& in, const std::string& source) {
  detail::line_reader lines(in, source, '#');
  lammps_data out;
  // The first line is a free-text title.
  if (!lines.skip_line()) fail(source, ": empty file");
  long long atoms = -1;
  std::array<bool, 3> box_seen{false, false, false};
  // Header: until the first section keyword.
  bool more = lines.advance();
  while (more && !detail::starts_section(lines.tokens())) {
    const auto& t = lines.tokens();
    if (t.size() == 2 && t[1] == "atoms") {
      atoms = lines.integer<long long>(t[0], "the atom count");
      if (atoms < 0) lines.error("negative atom count ", atoms);
    } else if (t.size() == 3 && t[1] == "atom" && t[2] == "types") {
      out.atom_types = lines.integer<int>(t[0], "the atom type count");
    } else if (t.size() == 4 && t[2].size() == 3 && t[2][0] >= 'x' && t[2][0] <= 'z' &&
               t[2].substr(1) == "lo" && t[3].size() == 3 && t[3][0] == t[2][0] &&
               t[3].substr(1) == "hi") {
      const int k = t[2][0] - 'x';
      out.lo[k] = lines.real(t[0], "the box lower bound");
      out.hi[k] = lines.real(t[1], "the box upper bound");
      if (!(out.hi[k] > out.lo[k]))
        lines.error("empty box along ", t[2], ": ", out.lo[k], " ", out.hi[k]);
      box_seen[k] = true;
    } else if (t.size() == 6 && t[3] == "xy") {
      lines.error("triclinic boxes (xy xz yz) are not supported");
    } else {
      lines.error("unsupported header line '", lines.text(),
                  "' (bpcm reads atom_style sphere: "
                  "atoms, atom types, xlo xhi, ylo yhi, zlo zhi)");
    }
    more = lines.advance();
  }
  if (atoms < 0) lines.error("the header has no 'N atoms' line");
  for (int k = 0; k < 3; ++k)
    if (!box_seen[k])
      lines.error("the header has no '", char('x' + k), "lo ", char('x' + k), "hi' line");
  std::unordered_map<long long, std::size_t> slot;
  bool have_atoms = false, have_velocities = false;
  while (more) {
    const std::string section(lines.tokens()[0]);
    if (lines.tokens().size() != 1)
      lines.error("unexpected fields after section name '", section, "'");
    if (section == "Atoms") {
      if (have_atoms) lines.error("a second Atoms section");
      have_atoms = true;
      // The header's count is not trusted for memory: a file that claims 10¹⁵ atoms fails at its
      // first missing line, not in the allocator.
      out.id.reserve(static_cast<std::size_t>(std::min<long long>(atoms, 1 << 20)));
      for (long long a = 0; a < atoms; ++a) {
        const auto& t = lines.next("an atom line (id type diameter density x y z [ix iy iz])");
        if (t.size() != 7 && t.size() != 10)
          lines.error(
              "expected 7 or 10 fields for atom_style sphere (id type diameter density x y "
              "z [ix iy iz]), got ",
              t.size());
        const long long id = lines.integer<long long>(t[0], "the atom id");
        const int type = lines.integer<int>(t[1], "the atom type");
        if (type < 1 || type > out.atom_types)
          lines.error("atom ", id, " has type ", type, " outside 1..", out.atom_types);
        const double d = lines.real(t[2], "the diameter"), rho = lines.real(t[3], "the density");
        if (!(d > 0.0)) lines.error("atom ", id, " has diameter ", d, " (must be > 0)");
        if (!(rho > 0.0)) lines.error("atom ", id, " has density ", rho, " (must be > 0)");
        if (!slot.emplace(id, out.id.size()).second) lines.error("duplicate atom id ", id);
        out.id.push_back(id);
        out.type.push_back(type);
        out.diameter.push_back(d);
        out.density.push_back(rho);
        out.x.emplace_back(lines.real(t[4], "x"), lines.real(t[5], "y"), lines.real(t[6], "z"));
        std::array<int, 3> image{0, 0, 0};
        if (t.size() == 10)
          for (int k = 0; k < 3; ++k) image[k] = lines.integer<int>(t[7 + k], "an image flag");
        out.image.push_back(image);
      }
      out.v.assign(out.id.size(), Eigen::Vector3d::Zero());
      out.omega.assign(out.id.size(), Eigen::Vector3d::Zero());
    } else if (section == "Velocities") {
      if (!have_atoms) lines.error("Velocities before Atoms");
      if (have_velocities) lines.error("a second Velocities section");
      have_velocities = true;
      for (long long a = 0; a < atoms; ++a) {
        const auto& t = lines.next(7, "a velocity line (id vx vy vz wx wy wz)");
        const long long id = lines.integer<long long>(t[0], "the atom id");
        const auto it = slot.find(id);
        if (it == slot.end()) lines.error("velocity for unknown atom id ", id);
        out.v[it->second] = {lines.real(t[1], "vx"), lines.real(t[2], "vy"),
                             lines.real(t[3], "vz")};
        out.omega[it->second] = {lines.real(t[4], "wx"), lines.real(t[5], "wy"),
                                 lines.real(t[6], "wz")};
      }
    } else {
      lines.error("unsupported section '", section, "' (bpcm reads Atoms and Velocities)");
    }
    more = lines.advance();
  }
  if (!have_atoms) fail(source, ": no Atoms section");
  return out;
}

inline lammps_data read_lammps_data(const std::filesystem::path& path) {
  std::ifstream in(path);
  require(static_cast<bool>(in), "cannot open LAMMPS data file ", path.string());
  return read_lammps_data(in, path.string());
}

}  // namespace bpcm
