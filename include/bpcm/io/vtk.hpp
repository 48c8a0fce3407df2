#pragma once
/// \file
/// VTK XML output that ParaView opens directly: one `.vtu` UnstructuredGrid per frame (blocks as
/// triangles/tetrahedra, particles as vertices, contacts as lines) with point and cell data, and a
/// `.pvd` collection per run that ties the frames to their times.
///
/// Every data array is written inline as base64 binary (little-endian, a UInt64 size header
/// encoded with the data), so a frame of 10⁵ particles with the usual fields is a few MB. (Raw
/// appended data is a third smaller, but readers that rebuild the offsets of a raw block, as
/// meshio does, can mismatch arrays whose offsets collide with the rebuilt ones.) Field data are
/// written as Float32 by default (ample for pictures; `precision::float64` keeps doubles). Every
/// file is written to a temporary name and renamed into place, so a crash mid-write never leaves a
/// truncated frame or collection.

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "bpcm/core/error.hpp"

namespace bpcm::vtk {

static_assert(std::endian::native == std::endian::little,
              "bpcm: the VTK writer assumes a little-endian machine");

/// VTK cell type ids used by the library.
enum class cell_type : std::uint8_t { vertex = 1, line = 3, triangle = 5, tetra = 10 };

enum class precision { float32, float64 };

/// One named array: `components` values per point (or per cell), stored flat.
struct field {
  std::string name;
  int components = 1;
  std::vector<double> values;
};

/// A mesh with its fields, written in one piece.
class unstructured_grid {
 public:
  /// Points are always stored with three coordinates; a 2D point gets z = 0.
  template <class Vector>
  void add_point(const Vector& p) {
    points_.push_back(p[0]);
    points_.push_back(p.size() > 1 ? p[1] : 0.0);
    points_.push_back(p.size() > 2 ? p[2] : 0.0);
  }
  /// Adds one cell over already added points (their indices).
  template <class Range>
  void add_cell(cell_type type, const Range& point_ids) {
    for (auto id : point_ids) {
      require(id >= 0 && static_cast<std::size_t>(id) < point_count(), "vtk cell ", cell_count(),
              " refers to point ", id, " but only ", point_count(), " points exist");
      connectivity_.push_back(static_cast<std::int64_t>(id));
    }
    offsets_.push_back(static_cast<std::int64_t>(connectivity_.size()));
    types_.push_back(static_cast<std::uint8_t>(type));
  }
  std::size_t point_count() const { return points_.size() / 3; }
  std::size_t cell_count() const { return types_.size(); }

  /// Adds a point (or cell) field; its length must match the current point (cell) count.
  void add_point_field(field f) { point_fields_.push_back(std::move(f)); }
  void add_cell_field(field f) { cell_fields_.push_back(std::move(f)); }

  /// Convenience: a field from a range of scalars or of fixed-size Eigen vectors.
  template <class Range>
  static field make_field(std::string name, const Range& range) {
    field f{std::move(name), 1, {}};
    for (const auto& item : range) {
      if constexpr (requires {
                      item.size();
                      item[0];
                    }) {
        f.components = static_cast<int>(item.size());
        for (int k = 0; k < f.components; ++k) f.values.push_back(static_cast<double>(item[k]));
      } else {
        f.values.push_back(static_cast<double>(item));
      }
    }
    return f;
  }

  /// Writes the grid as `path` (.vtu), atomically.
  void write(const std::filesystem::path& path, precision p = precision::float32) const {
    check_fields(point_fields_, point_count(), "point");
    check_fields(cell_fields_, cell_count(), "cell");
    std::string xml;
    auto array = [&](const std::string& type, const std::string& name, int components,
                     const std::string& bytes) {
      const std::uint64_t size = bytes.size();
      std::string block(reinterpret_cast<const char*>(&size), sizeof size);
      block += bytes;
      xml += "        <DataArray type=\"" + type + "\" Name=\"" + name +
             "\" NumberOfComponents=\"" + std::to_string(components) + "\" format=\"binary\">" +
             base64(block) + "</DataArray>\n";
    };
    const std::string real = p == precision::float32 ? "Float32" : "Float64";
    auto reals = [p](const std::vector<double>& v) {
      return p == precision::float32 ? pack<float>(v) : pack<double>(v);
    };
    xml +=
        "<?xml version=\"1.0\"?>\n"
        "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
        "header_type=\"UInt64\">\n  <UnstructuredGrid>\n    <Piece NumberOfPoints=\"" +
        std::to_string(point_count()) + "\" NumberOfCells=\"" + std::to_string(cell_count()) +
        "\">\n";
    xml += "      <PointData>\n";
    for (const auto& f : point_fields_) array(real, f.name, f.components, reals(f.values));
    xml += "      </PointData>\n      <CellData>\n";
    for (const auto& f : cell_fields_) array(real, f.name, f.components, reals(f.values));
    xml += "      </CellData>\n      <Points>\n";
    array(real, "Points", 3, reals(points_));
    xml += "      </Points>\n      <Cells>\n";
    array("Int64", "connectivity", 1, pack<std::int64_t>(connectivity_));
    array("Int64", "offsets", 1, pack<std::int64_t>(offsets_));
    array("UInt8", "types", 1, pack<std::uint8_t>(types_));
    xml += "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
    write_atomically(path, xml);
  }

  /// Writes `content` to `path` through a temporary file and a rename.
  static void write_atomically(const std::filesystem::path& path, const std::string& content) {
    if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
    const std::filesystem::path tmp = path.string() + ".tmp";
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      require(static_cast<bool>(out), "cannot open ", tmp.string(), " for writing");
      out.write(content.data(), static_cast<std::streamsize>(content.size()));
      out.flush();
      require(static_cast<bool>(out), "writing ", tmp.string(), " failed (disk full?)");
    }
    std::filesystem::rename(tmp, path);
  }

 private:
  static std::string base64(const std::string& bytes) {
    static constexpr char digits[] =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((bytes.size() + 2) / 3 * 4);
    for (std::size_t i = 0; i < bytes.size(); i += 3) {
      const std::size_t n = std::min<std::size_t>(3, bytes.size() - i);
      std::uint32_t word = 0;
      for (std::size_t k = 0; k < 3; ++k)
        word = word << 8 | (k < n ? static_cast<unsigned char>(bytes[i + k]) : 0u);
      for (std::size_t k = 0; k < 4; ++k)
        out += k <= n ? digits[(word >> (18 - 6 * k)) & 63u] : '=';
    }
    return out;
  }
  template <class T, class Source>
  static std::string pack(const std::vector<Source>& values) {
    std::string bytes(values.size() * sizeof(T), '\0');
    for (std::size_t i = 0; i < values.size(); ++i) {
      const T v = static_cast<T>(values[i]);
      std::memcpy(bytes.data() + i * sizeof(T), &v, sizeof(T));
    }
    return bytes;
  }
  static void check_fields(const std::vector<field>& fields, std::size_t count, const char* kind) {
    for (const auto& f : fields)
      require(f.components > 0 && f.values.size() == count * static_cast<std::size_t>(f.components),
              "vtk ", kind, " field '", f.name, "' has ", f.values.size(), " values for ", count,
              " ", kind, "s of ", f.components, " components");
  }

  std::vector<double> points_;
  std::vector<std::int64_t> connectivity_, offsets_;
  std::vector<std::uint8_t> types_;
  std::vector<field> point_fields_, cell_fields_;
};

/// A `.pvd` collection: one entry per (time, frame file, part). Rewritten after every frame so
/// that a run stopped at any point leaves a collection that opens in ParaView.
class pvd_series {
 public:
  explicit pvd_series(std::filesystem::path path) : path_(std::move(path)) {}

  /// Registers `frame` (a path relative to the .pvd's folder is stored) at `time`; `part`
  /// separates blocks, particles and contacts of the same frame.
  void add(double time, const std::filesystem::path& frame, int part = 0) {
    entries_.push_back(
        {time, std::filesystem::relative(frame, path_.parent_path()).string(), part});
    std::string xml =
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" "
        "byte_order=\"LittleEndian\">\n  <Collection>\n";
    for (const auto& e : entries_) {
      std::ostringstream t;
      t.precision(12);
      t << e.time;
      xml += "    <DataSet timestep=\"" + t.str() + "\" part=\"" + std::to_string(e.part) +
             "\" file=\"" + e.file + "\"/>\n";
    }
    xml += "  </Collection>\n</VTKFile>\n";
    unstructured_grid::write_atomically(path_, xml);
  }
  std::size_t size() const { return entries_.size(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  struct entry {
    double time;
    std::string file;
    int part;
  };
  std::filesystem::path path_;
  std::vector<entry> entries_;
};

}  // namespace bpcm::vtk
