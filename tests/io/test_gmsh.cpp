// Gmsh .msh 4.1 reader and writer: meshes made by gmsh (tests/data, from the .geo files there),
// exact round trips, and a catalogue of malformed files, each with its message and line.
#include <doctest/doctest.h>

#include "approx.hpp"

#include <algorithm>
#include <bpcm/io.hpp>
#include <bpcm/mesh.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

using namespace bpcm;

namespace {

const std::string data_dir = BPCM_TEST_DATA_DIR;

template <int D>
double cell_measure(const simplex_mesh<D>& m, bpcm::index c) {
  const auto& n = m.cells[c];
  if constexpr (D == 2) {
    const vec<2> a = m.nodes[n[1]] - m.nodes[n[0]], b = m.nodes[n[2]] - m.nodes[n[0]];
    return 0.5 * (a.x() * b.y() - a.y() * b.x());
  } else {
    return (m.nodes[n[1]] - m.nodes[n[0]])
               .cross(m.nodes[n[2]] - m.nodes[n[0]])
               .dot(m.nodes[n[3]] - m.nodes[n[0]]) /
           6.0;
  }
}

template <int D>
double region_measure(const simplex_mesh<D>& m, int region) {
  double sum = 0.0;
  for (bpcm::index c = 0; c < static_cast<bpcm::index>(m.cells.size()); ++c)
    if (m.region(c) == region) sum += cell_measure(m, c);
  return sum;
}

template <int D>
double min_measure(const simplex_mesh<D>& m) {
  double lo = 1e300;
  for (bpcm::index c = 0; c < static_cast<bpcm::index>(m.cells.size()); ++c)
    lo = std::min(lo, cell_measure(m, c));
  return lo;
}

/// Length (2D) or area (3D) of a list of facets.
template <int D>
double facets_measure(const simplex_mesh<D>& m,
                      const std::vector<std::array<bpcm::index, D>>& facets) {
  double sum = 0.0;
  for (const auto& f : facets) {
    if constexpr (D == 2)
      sum += (m.nodes[f[1]] - m.nodes[f[0]]).norm();
    else
      sum += 0.5 * (m.nodes[f[1]] - m.nodes[f[0]]).cross(m.nodes[f[2]] - m.nodes[f[0]]).norm();
  }
  return sum;
}

template <int D>
void check_same(const gmsh_mesh<D>& a, const gmsh_mesh<D>& b) {
  REQUIRE(a.mesh.nodes.size() == b.mesh.nodes.size());
  REQUIRE(a.mesh.cells.size() == b.mesh.cells.size());
  for (std::size_t n = 0; n < a.mesh.nodes.size(); ++n) CHECK(a.mesh.nodes[n] == b.mesh.nodes[n]);
  CHECK(a.mesh.cells == b.mesh.cells);
  for (bpcm::index c = 0; c < static_cast<bpcm::index>(a.mesh.cells.size()); ++c)
    CHECK(a.mesh.region(c) == b.mesh.region(c));
  REQUIRE(a.groups.size() == b.groups.size());
  for (std::size_t g = 0; g < a.groups.size(); ++g) {
    CHECK(a.groups[g].dim == b.groups[g].dim);
    CHECK(a.groups[g].tag == b.groups[g].tag);
    CHECK(a.groups[g].name == b.groups[g].name);
    CHECK(a.groups[g].nodes == b.groups[g].nodes);
    CHECK(a.groups[g].facets == b.groups[g].facets);
  }
  REQUIRE(a.physical_names.size() == b.physical_names.size());
  for (std::size_t p = 0; p < a.physical_names.size(); ++p) {
    CHECK(a.physical_names[p].name == b.physical_names[p].name);
    CHECK(a.physical_names[p].tag == b.physical_names[p].tag);
  }
}

template <int D>
gmsh_mesh<D> round_trip(const gmsh_mesh<D>& m) {
  std::stringstream s;
  write_gmsh<D>(s, m);
  return read_gmsh<D>(s, "round_trip.msh");
}

bool gmsh_available() {
  return std::system("gmsh --version > /dev/null 2>&1") == 0;
}

}  // namespace

TEST_CASE("gmsh 2D: two physical surfaces, boundary curves and a point from two_materials.geo") {
  const auto g = read_gmsh<2>(data_dir + "/two_materials.msh");
  const auto& m = g.mesh;
  REQUIRE(m.cells.size() > 40);
  CHECK(m.nodes.size() == g.node_tags.size());
  CHECK(m.cells.size() == g.cell_tags.size());
  // The left surface is drawn clockwise in the .geo, so Gmsh wrote its triangles clockwise.
  CHECK(g.reoriented > 0);
  CHECK(min_measure(m) > 0.0);
  const int rock = g.region("rock"), soil = g.region("soil");
  CHECK(rock == 1);
  CHECK(soil == 2);
  CHECK(g.region_name(2) == "soil");
  CHECK(region_measure(m, rock) == bpcm::test::rel(1.2).epsilon(1e-12));
  CHECK(region_measure(m, soil) == bpcm::test::rel(0.8).epsilon(1e-12));
  CHECK_THROWS_WITH(g.region("clay"),
                    doctest::Contains("no 2-dimensional physical group named 'clay'"));

  const auto& base = g.group("base");
  CHECK(base.dim == 1);
  CHECK(base.tag == 11);
  for (bpcm::index n : base.nodes) CHECK(m.nodes[n].y() == 0.0);
  CHECK(facets_measure<2>(m, base.facets) == bpcm::test::rel(2.0).epsilon(1e-12));
  const auto& top = g.group("top");
  for (bpcm::index n : top.nodes) CHECK(m.nodes[n].y() == 1.0);
  CHECK(base.nodes.size() == base.facets.size() + 1);  // an open polyline
  const auto& anchor = g.group("anchor");
  REQUIRE(anchor.nodes.size() == 1);
  CHECK(m.nodes[anchor.nodes[0]] == vec<2>(0.0, 0.0));
  CHECK(anchor.facets.empty());

  // Conforming: the free edges are exactly the outer boundary (perimeter 6).
  const auto boundary = free_facets<2>(m.nodes, m.cells);
  double perimeter = 0.0;
  for (const auto& f : boundary) perimeter += (m.nodes[f.nodes[1]] - m.nodes[f.nodes[0]]).norm();
  CHECK(perimeter == bpcm::test::rel(6.0).epsilon(1e-12));
}

TEST_CASE("gmsh 3D: box with bottom and top surfaces from box.geo") {
  const auto g = read_gmsh<3>(data_dir + "/box.msh");
  const auto& m = g.mesh;
  REQUIRE(m.cells.size() > 50);
  CHECK(min_measure(m) > 0.0);
  CHECK(region_measure(m, g.region("block")) == bpcm::test::rel(0.2).epsilon(1e-12));
  const auto& bottom = g.group("bottom");
  CHECK(bottom.dim == 2);
  for (bpcm::index n : bottom.nodes) CHECK(m.nodes[n].z() == 0.0);
  CHECK(facets_measure<3>(m, bottom.facets) == bpcm::test::rel(0.5).epsilon(1e-12));
  for (bpcm::index n : g.group("top").nodes) CHECK(m.nodes[n].z() == bpcm::test::rel(0.4));
  double area = 0.0;
  for (const auto& f : free_facets<3>(m.nodes, m.cells))
    area += 0.5 * (m.nodes[f.nodes[1]] - m.nodes[f.nodes[0]])
                      .cross(m.nodes[f.nodes[2]] - m.nodes[f.nodes[0]])
                      .norm();
  CHECK(area == bpcm::test::rel(2 * (0.5 + 0.4 + 0.2)).epsilon(1e-12));
}

TEST_CASE("gmsh round trip of the gmsh-made meshes is exact") {
  const auto g2 = read_gmsh<2>(data_dir + "/two_materials.msh");
  const auto back2 = round_trip(g2);
  check_same(g2, back2);
  CHECK(back2.reoriented == 0);  // already positive after the first read
  const auto g3 = read_gmsh<3>(data_dir + "/box.msh");
  check_same(g3, round_trip(g3));
}

TEST_CASE("gmsh round trip of structured meshes, with regions and node sets") {
  gmsh_mesh<2> g;
  g.mesh = structured_rectangle({0.0, 0.0}, {3.0, 1.0}, 6, 2);
  for (bpcm::index c = 0; c < static_cast<bpcm::index>(g.mesh.cells.size()); ++c)
    g.mesh.cell_region.push_back(c % 3 == 0 ? 0 : 4 + c % 2);  // interleaved, with region 0
  g.physical_names = {{2, 4, "a"}, {2, 5, "b c"}, {1, 9, "left"}};
  gmsh_group<2> left{1, 9, "left", {}, {}};
  for (bpcm::index n = 0; n < static_cast<bpcm::index>(g.mesh.nodes.size()); ++n)
    if (g.mesh.nodes[n].x() == 0.0) left.nodes.push_back(n);
  g.groups.push_back(left);  // nodes only: written as point elements
  const auto back = round_trip(g);
  check_same(g, back);
  CHECK(back.region("b c") == 5);

  gmsh_mesh<3> b;
  b.mesh = structured_box({0.0, 0.0, 0.0}, {1.0, 2.0, 3.0}, 2, 2, 3);
  const auto back3 = round_trip(b);
  check_same(b, back3);
  CHECK(back3.mesh.cell_region == std::vector<int>(b.mesh.cells.size(), 0));
}

TEST_CASE("gmsh writer rejects inconsistent meshes") {
  std::ostringstream out;
  auto m = structured_rectangle({0.0, 0.0}, {1.0, 1.0}, 1, 1);
  m.cell_region = {1};
  CHECK_THROWS_WITH(write_gmsh<2>(out, m), doctest::Contains("cell_region has 1 entries for 2"));
  m.cell_region = {1, -2};
  CHECK_THROWS_WITH(write_gmsh<2>(out, m), doctest::Contains("negative region -2"));
  m.cell_region.clear();
  m.cells[1][2] = 7;
  CHECK_THROWS_WITH(write_gmsh<2>(out, m), doctest::Contains("cell 1 refers to node 7"));
}

TEST_CASE("gmsh: meshes made by the installed gmsh at test time (skipped without gmsh)") {
  if (!gmsh_available()) {
    MESSAGE("gmsh is not installed; the committed .msh files are tested instead");
    return;
  }
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(BPCM_TEST_BINARY_DIR) / "io_gmsh";
  fs::create_directories(dir);
  const std::string fresh = (dir / "two_materials.msh").string();
  const std::string cmd = "gmsh -2 -format msh41 " + data_dir + "/two_materials.geo -o " + fresh +
                          " > " + (dir / "gmsh.log").string() + " 2>&1";
  REQUIRE(std::system(cmd.c_str()) == 0);
  const auto g = read_gmsh<2>(fresh);
  CHECK(region_measure(g.mesh, g.region("rock")) == bpcm::test::rel(1.2).epsilon(1e-12));
  CHECK(region_measure(g.mesh, g.region("soil")) == bpcm::test::rel(0.8).epsilon(1e-12));

  // gmsh reads what write_gmsh writes and saves the same mesh again.
  const std::string ours = (dir / "ours.msh").string(), resaved = (dir / "resaved.msh").string();
  write_gmsh<2>(ours, g.mesh, g.physical_names, g.groups);
  const std::string cmd2 = "gmsh " + ours + " -save -format msh41 -o " + resaved + " > " +
                           (dir / "gmsh2.log").string() + " 2>&1";
  REQUIRE(std::system(cmd2.c_str()) == 0);
  const auto again = read_gmsh<2>(resaved);
  CHECK(again.mesh.cells.size() == g.mesh.cells.size());
  CHECK(again.mesh.nodes.size() == g.mesh.nodes.size());
  CHECK(region_measure(again.mesh, again.region("soil")) == bpcm::test::rel(0.8).epsilon(1e-12));
  CHECK(facets_measure<2>(again.mesh, again.group("base").facets) ==
        bpcm::test::rel(2.0).epsilon(1e-12));
}

// ---- malformed files ----------------------------------------------------------------------

namespace {

// Two triangles on the unit square, one physical surface. Line numbers matter below.
const std::vector<std::string> square_lines = {
    "$MeshFormat",          // 1
    "4.1 0 8",              // 2
    "$EndMeshFormat",       // 3
    "$PhysicalNames",       // 4
    "1",                    // 5
    "2 1 \"rock\"",         // 6
    "$EndPhysicalNames",    // 7
    "$Entities",            // 8
    "0 0 1 0",              // 9
    "1 0 0 0 1 1 0 1 1 0",  // 10
    "$EndEntities",         // 11
    "$Nodes",               // 12
    "1 4 1 4",              // 13
    "2 1 0 4",              // 14
    "1",                    // 15
    "2",                    // 16
    "3",                    // 17
    "4",                    // 18
    "0 0 0",                // 19
    "1 0 0",                // 20
    "1 1 0",                // 21
    "0 1 0",                // 22
    "$EndNodes",            // 23
    "$Elements",            // 24
    "1 2 1 2",              // 25
    "2 1 2 2",              // 26
    "1 1 2 3",              // 27
    "2 1 3 4",              // 28
    "$EndElements",         // 29
};

struct edit {
  int line;          // 1-based line to replace, or to insert before when `insert`
  std::string text;  // replacement ("\n" makes several lines); "<drop>" deletes the line
  bool insert = false;
};

std::string square_with(const std::vector<edit>& edits, int truncate_after = 0) {
  std::vector<std::string> lines = square_lines;
  // Apply from the bottom up so that line numbers refer to the original file.
  std::vector<edit> sorted = edits;
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const edit& a, const edit& b) { return a.line > b.line; });
  for (const auto& e : sorted) {
    if (e.insert)
      lines.insert(lines.begin() + (e.line - 1), e.text);
    else if (e.text == "<drop>")
      lines.erase(lines.begin() + (e.line - 1));
    else
      lines[e.line - 1] = e.text;
  }
  if (truncate_after > 0) lines.resize(truncate_after);
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

std::string read_error_2d(const std::string& text) {
  std::istringstream in(text);
  try {
    read_gmsh<2>(in, "bad.msh");
  } catch (const error& e) {
    return e.what();
  }
  return "no error";
}

struct bad_case {
  const char* what;
  std::vector<edit> edits;
  int truncate_after;
  int line;
  const char* message;
};

}  // namespace

TEST_CASE("gmsh: the unmodified square reads") {
  std::istringstream in(square_with({}));
  const auto g = read_gmsh<2>(in);
  CHECK(g.mesh.cells.size() == 2);
  CHECK(g.mesh.cell_region == std::vector<int>{1, 1});
  CHECK(g.reoriented == 0);
  CHECK(region_measure(g.mesh, 1) == bpcm::test::rel(1.0));
}

TEST_CASE("gmsh: malformed files name the line and what was expected") {
  const std::vector<bad_case> cases = {
      {"old version", {{2, "2.2 0 8"}}, 0, 2, "unsupported .msh version '2.2', expected 4.1"},
      {"binary", {{2, "4.1 1 8"}}, 0, 2, "binary .msh files are not supported"},
      {"data size", {{2, "4.1 0 4"}}, 0, 2, "expected data size 8, got '4'"},
      {"format fields",
       {{2, "4.1 0"}},
       0,
       2,
       "expected version, file type and data size (3 fields), got 2 fields"},
      {"unclosed format", {{3, "$Nodes"}}, 0, 3, "expected $EndMeshFormat, got '$Nodes'"},
      {"format not first",
       {{1, "<drop>"}, {2, "<drop>"}, {3, "<drop>"}},
       0,
       1,
       "expected $MeshFormat as the first section, got '$PhysicalNames'"},
      {"text between sections",
       {{8, "hello", true}},
       0,
       8,
       "expected a section header such as $Nodes, got 'hello'"},
      {"unquoted name", {{6, "2 1 rock"}}, 0, 6, "expected a quoted physical name, got '2 1 rock'"},
      {"entity fields",
       {{10, "1 0 0 0 1 1 0 1 1 0 7"}},
       0,
       10,
       "entity 1 of dimension 2: expected 10 fields, got 11"},
      {"entity physical count",
       {{10, "1 0 0 0 1 1 0 5 1 0"}},
       0,
       10,
       "entity 1 declares 5 physical tags"},
      {"two regions on one entity",
       {{10, "1 0 0 0 1 1 0 2 1 2 0"}},
       0,
       26,
       "is in 2 physical groups (tags 1, 2"},
      {"no entities",
       {{8, "<drop>"}, {9, "<drop>"}, {10, "<drop>"}, {11, "<drop>"}},
       0,
       8,
       "$Nodes before $Entities"},
      {"node total too large",
       {{13, "1 5 1 5"}},
       0,
       13,
       "this line declares 5 nodes but the 1 node blocks hold 4"},
      {"node block too large",
       {{13, "1 5 1 5"}, {14, "2 1 0 5"}},
       0,
       19,
       "expected a node tag (1 field), got 3 fields: '0 0 0'"},
      {"node block too small",
       {{13, "1 3 1 4"}, {14, "2 1 0 3"}},
       0,
       18,
       "expected node coordinates (3 fields), got 1 field: '4'"},
      {"node tag out of range",
       {{13, "1 4 1 3"}},
       0,
       18,
       "node tag 4 outside the range [1, 3] declared at line 13"},
      {"duplicate node tag", {{16, "1"}}, 0, 16, "duplicate node tag 1 (first at line 15)"},
      {"non-numeric node tag",
       {{17, "three"}},
       0,
       17,
       "expected a node tag (an integer), got 'three'"},
      {"non-numeric coordinate",
       {{20, "1 zero 0"}},
       0,
       20,
       "expected y (a finite number), got 'zero'"},
      {"parametric flag", {{14, "2 1 3 4"}}, 0, 14, "expected parametric flag 0 or 1, got 3"},
      {"unclosed nodes", {{23, "$EndNode"}}, 0, 23, "expected $EndNodes, got '$EndNode'"},
      {"node off the plane",
       {{21, "1 1 0.5"}},
       0,
       21,
       "node 3 has z = 0.5; a 2D mesh must lie in the plane z = 0"},
      {"element total",
       {{25, "1 3 1 3"}},
       0,
       25,
       "this line declares 3 elements but the 1 element blocks hold 2"},
      {"undeclared entity",
       {{26, "2 7 2 2"}},
       0,
       26,
       "element block on entity 7 of dimension 2, which $Entities does not declare"},
      {"dangling node",
       {{28, "2 1 3 9"}},
       0,
       28,
       "element 2 refers to node 9, which $Nodes does not hold"},
      {"duplicate element", {{28, "1 1 3 4"}}, 0, 28, "duplicate element tag 1"},
      {"element field count",
       {{27, "1 1 2"}},
       0,
       27,
       "expected an element tag and its node tags (4 fields), got 3 fields"},
      {"non-numeric element node",
       {{27, "1 1 2 x"}},
       0,
       27,
       "expected a node tag (an integer), got 'x'"},
      {"quadrangles",
       {{25, "1 1 1 1"}, {26, "2 1 3 1"}, {27, "1 1 2 3 4"}, {28, "<drop>"}},
       0,
       26,
       "element type 3 (4-node quadrangle) is not supported"},
      {"tetrahedra in 2D",
       {{26, "2 1 4 2"}},
       0,
       26,
       "a 2D mesh cannot hold 4-node tetrahedron elements (type 4); read the file with "
       "read_gmsh<3>"},
      {"degenerate triangle",
       {{21, "2 0 0"}},
       0,
       27,
       "triangle element 1 is degenerate (signed area 0)"},
      {"unclosed elements", {{29, "$End"}}, 0, 29, "expected $EndElements, got '$End'"},
      {"truncated in elements",
       {},
       27,
       27,
       "unexpected end of file, expected an element tag and its node tags"},
      {"truncated after nodes", {}, 23, 23, "end of file without an $Elements section"},
      {"unclosed unknown section",
       {{30, "$NodeData\n1", true}},
       0,
       31,
       "unexpected end of file, expected $EndNodeData (section opened at line 30)"},
      {"duplicate section", {{30, "$Nodes", true}}, 0, 30, "duplicate $Nodes section"},
      {"empty", {}, 0, 2, "empty file, expected $MeshFormat"},
  };
  for (const auto& c : cases) {
    CAPTURE(c.what);
    std::string text = square_with(c.edits, c.truncate_after);
    if (std::string(c.what) == "empty") text = "\n\n";
    const std::string message = read_error_2d(text);
    const std::string where = "bpcm: bad.msh:" + std::to_string(c.line) + ": ";
    CHECK(message.starts_with(where));
    CHECK(message.find(c.message) != std::string::npos);
    if (!message.starts_with(where) || message.find(c.message) == std::string::npos)
      MESSAGE("got: " << message);
  }
}

TEST_CASE("gmsh: a clockwise triangle is reordered, unknown sections are skipped") {
  std::istringstream in(
      square_with({{27, "1 1 3 2"}, {24, "$Comments\nmade by hand\n$EndComments", true}}));
  const auto g = read_gmsh<2>(in);
  CHECK(g.reoriented == 1);
  CHECK(min_measure(g.mesh) == bpcm::test::rel(0.5));
  CHECK(g.mesh.cells[0] == std::array<bpcm::index, 3>{0, 1, 2});
}

TEST_CASE("gmsh: wrong dimension and missing files") {
  CHECK_THROWS_WITH(read_gmsh<2>(data_dir + "/box.msh"),
                    doctest::Contains("read the file with read_gmsh<3>"));
  CHECK_THROWS_WITH(
      read_gmsh<3>(data_dir + "/two_materials.msh"),
      doctest::Contains(
          "holds no tetrahedra (element type 4); a 2D mesh is read with read_gmsh<2>"));
  CHECK_THROWS_WITH(read_gmsh<2>(data_dir + "/no_such_file.msh"),
                    doctest::Contains("cannot open Gmsh file"));
  // A physical point on a node that no triangle uses.
  std::istringstream in(
      "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n"
      "$Entities\n1 0 1 0\n5 5 5 0 1 7\n1 0 0 0 1 1 0 1 1 0\n$EndEntities\n"  // lines 4-8
      "$Nodes\n2 5 1 5\n0 5 0 1\n5\n5 5 0\n2 1 0 4\n1\n2\n3\n4\n"             // lines 9-18
      "0 0 0\n1 0 0\n1 1 0\n0 1 0\n$EndNodes\n"                               // lines 19-23
      "$Elements\n2 3 1 3\n0 5 15 1\n3 5\n2 1 2 2\n1 1 2 3\n2 1 3 4\n$EndElements\n");
  const std::string message = [&] {
    try {
      read_gmsh<2>(in, "bad.msh");
    } catch (const error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  }();
  CHECK(message == "bpcm: bad.msh:27: physical group 7 uses node 5, which no triangle uses");
}

TEST_CASE("gmsh: parametric node coordinates, CRLF line ends, partitioned files") {
  // A surface block with parametric coordinates carries u v after x y z.
  std::istringstream para(square_with({{14, "2 1 1 4"},
                                       {19, "0 0 0 0 0"},
                                       {20, "1 0 0 1 0"},
                                       {21, "1 1 0 1 1"},
                                       {22, "0 1 0 0 1"}}));
  const auto g = read_gmsh<2>(para);
  CHECK(g.mesh.nodes[2] == vec<2>(1.0, 1.0));
  CHECK(read_error_2d(square_with({{14, "2 1 1 4"}})) ==
        "bpcm: bad.msh:19: expected node coordinates (5 fields), got 3 fields: '0 0 0'");

  std::string crlf;
  for (const auto& l : square_lines) crlf += l + "\r\n";
  std::istringstream windows(crlf);
  CHECK(read_gmsh<2>(windows).mesh.cells.size() == 2);

  CHECK(read_error_2d(square_with({{12, "$PartitionedEntities\n$EndPartitionedEntities", true}})) ==
        "bpcm: bad.msh:12: partitioned meshes are not supported; save the mesh unpartitioned");
}
