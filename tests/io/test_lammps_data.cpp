#include <doctest/doctest.h>

#include "support.hpp"

#include <bpcm/io/lammps_data.hpp>
#include <sstream>

namespace {
const char* good = R"(LAMMPS data file via write_data, version 29 Sep 2021

3 atoms
2 atom types

0 4 xlo xhi
0 2 ylo yhi
-1 5 zlo zhi

Atoms # sphere

7 2 1 1.9099 0.5 0.5 0 0 0 0
3 1 1.5 2.0 1.5 0.5 1.0 1 -1 0
9 1 1 1.9099 2.5 1.5 2.0

Velocities

3 1 2 3 0.1 0.2 0.3
7 0 0 0 0 0 0
9 -1 0 0.5 0 0 1
)";

bpcm::lammps_data parse(const std::string& text) {
  std::istringstream in(text);
  return bpcm::read_lammps_data(in, "t.data");
}
using bpcm::test::with;
}  // namespace

TEST_CASE("LAMMPS sphere data: atoms, box, image flags and velocities") {
  const auto d = parse(good);
  REQUIRE(d.size() == 3);
  CHECK(d.atom_types == 2);
  CHECK(d.lo.z() == -1);
  CHECK(d.hi.x() == 4);
  CHECK(d.id[1] == 3);
  CHECK(d.type[1] == 1);
  CHECK(d.diameter[1] == 1.5);
  CHECK(d.density[1] == 2.0);
  CHECK(d.x[1] == Eigen::Vector3d(1.5, 0.5, 1.0));
  CHECK(d.image[1] == std::array<int, 3>{1, -1, 0});
  CHECK(d.v[1] == Eigen::Vector3d(1, 2, 3));
  CHECK(d.omega[1] == Eigen::Vector3d(0.1, 0.2, 0.3));
  CHECK(d.v[2] == Eigen::Vector3d(-1, 0, 0.5));
}

TEST_CASE("malformed LAMMPS data files name the line") {
  const std::string text = good;
  CHECK_THROWS_WITH(parse(with(text, "3 atoms", "3 atomz")),
                    doctest::Contains("t.data:3: unsupported header line '3 atomz'"));
  CHECK_THROWS_WITH(parse(with(text, "1.5 2.0 1.5", "-1.5 2.0 1.5")),
                    doctest::Contains("t.data:13: atom 3 has diameter -1.5"));
  CHECK_THROWS_WITH(parse(with(text, "9 1 1 1.9099", "7 1 1 1.9099")),
                    doctest::Contains("t.data:14: duplicate atom id 7"));
  CHECK_THROWS_WITH(parse(with(text, "3 1 1.5", "3 5 1.5")),
                    doctest::Contains("t.data:13: atom 3 has type 5 outside 1..2"));
  CHECK_THROWS_WITH(parse(with(text, "2.5 1.5 2.0", "2.5 1.5")),
                    doctest::Contains("t.data:14: expected 7 or 10 fields"));
  CHECK_THROWS_WITH(parse(with(text, "9 -1 0 0.5", "8 -1 0 0.5")),
                    doctest::Contains("t.data:20: velocity for unknown atom id 8"));
  CHECK_THROWS_WITH(parse(with(text, "0.5 0.5 0 0 0 0", "0.5 x 0 0 0 0")),
                    doctest::Contains("t.data:12: expected y (a finite number), got 'x'"));
  CHECK_THROWS_WITH(parse(with(text, "Velocities", "Bonds")),
                    doctest::Contains("t.data:16: unsupported section 'Bonds'"));
  CHECK_THROWS_WITH(parse(text.substr(0, text.find("9 1 1 1.9099"))),
                    doctest::Contains("unexpected end of file"));
  CHECK_THROWS_WITH(parse(with(text, "0 2 ylo yhi\n", "")), doctest::Contains("no 'ylo yhi' line"));
}
