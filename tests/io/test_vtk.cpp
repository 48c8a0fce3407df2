// VTK output is checked by reading it back with an independent reader (meshio, Debian
// python3-meshio) through scripts/vtu_summary.py.
#include <doctest/doctest.h>

#include <array>
#include <bpcm/io/vtk.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

namespace {
std::string run(const std::string& command) {
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
  REQUIRE(pipe);
  std::string out;
  char buffer[512];
  while (fgets(buffer, sizeof buffer, pipe.get())) out += buffer;
  return out;
}
}  // namespace

TEST_CASE("vtu frame round trip through an independent VTK reader") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(BPCM_TEST_BINARY_DIR) / "vtk_roundtrip";
  fs::remove_all(dir);
  bpcm::vtk::unstructured_grid grid;
  // Two triangles (a unit square) and three particles as vertices.
  for (auto p :
       {Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 0), Eigen::Vector2d(1, 1), Eigen::Vector2d(0, 1),
        Eigen::Vector2d(2, 0.5), Eigen::Vector2d(2, 1.5), Eigen::Vector2d(2.5, 1)})
    grid.add_point(p);
  grid.add_cell(bpcm::vtk::cell_type::triangle, std::array<int, 3>{0, 1, 2});
  grid.add_cell(bpcm::vtk::cell_type::triangle, std::array<int, 3>{0, 2, 3});
  for (int i = 4; i < 7; ++i) grid.add_cell(bpcm::vtk::cell_type::vertex, std::array<int, 1>{i});
  grid.add_point_field(bpcm::vtk::unstructured_grid::make_field(
      "velocity", std::vector<Eigen::Vector3d>(7, Eigen::Vector3d(1, 2, 3))));
  grid.add_cell_field(
      bpcm::vtk::unstructured_grid::make_field("radius", std::vector<double>{0, 0, 0.5, 0.25, 1}));
  const fs::path frame = dir / "frame_0000.vtu";
  grid.write(frame);
  CHECK(fs::exists(frame));
  CHECK_FALSE(fs::exists(frame.string() + ".tmp"));

  bpcm::vtk::pvd_series series(dir / "run.pvd");
  series.add(0.0, frame);
  series.add(0.5, dir / "frame_0001.vtu");
  std::ifstream pvd(dir / "run.pvd");
  std::stringstream text;
  text << pvd.rdbuf();
  CHECK(text.str().find("timestep=\"0.5\"") != std::string::npos);
  CHECK(text.str().find("file=\"frame_0000.vtu\"") != std::string::npos);

  const std::string summary = run(std::string(BPCM_PYTHON) + " " + BPCM_SOURCE_DIR +
                                  "/scripts/vtu_summary.py " + frame.string() + " 2>&1");
  INFO(summary);
  CHECK(summary.find("points 7") != std::string::npos);
  CHECK(summary.find("cells triangle 2") != std::string::npos);
  CHECK(summary.find("cells vertex 3") != std::string::npos);
  CHECK(summary.find("point_field velocity 3 42") != std::string::npos);
  CHECK(summary.find("cell_field radius 1 1.75") != std::string::npos);
  CHECK(summary.find("points_sum 13.5") != std::string::npos);
}

TEST_CASE("vtu writer rejects inconsistent input by name") {
  bpcm::vtk::unstructured_grid grid;
  grid.add_point(Eigen::Vector3d(0, 0, 0));
  CHECK_THROWS_WITH(grid.add_cell(bpcm::vtk::cell_type::line, std::array<int, 2>{0, 3}),
                    doctest::Contains("vtk cell 0 refers to point 3"));
  grid.add_point_field({"speed", 1, {1.0, 2.0}});
  CHECK_THROWS_WITH(grid.write(std::filesystem::path(BPCM_TEST_BINARY_DIR) / "bad.vtu"),
                    doctest::Contains("point field 'speed' has 2 values for 1 points"));
}
