// A catalogue of bad inputs: each must be rejected with a bpcm::error whose message names the
// entity and the value (or the line / byte where a file goes wrong).
#include <doctest/doctest.h>

#include "model_config.hpp"
#include "support.hpp"

#include <bpcm/block.hpp>
#include <bpcm/io/checkpoint.hpp>
#include <bpcm/io/gmsh_reader.hpp>
#include <bpcm/io/lammps_data.hpp>
#include <bpcm/law.hpp>
#include <bpcm/mesh/structured.hpp>
#include <bpcm/observe/validation.hpp>
#include <bpcm/solve/model.hpp>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

using namespace bpcm;

namespace {
using soft_2d = test::model_config<2, mohr_coulomb_softening>;

mohr_coulomb_softening::properties rock() {
  mohr_coulomb_softening::properties p;
  p.elastic = elastic_moduli::from_young_poisson(1e9, 0.25);
  p.cohesion = 1e6;
  p.tension = 1e5;
  p.friction_deg = 30;
  p.dilation_deg = 5;
  return p;
}

contact_material contacts() {
  contact_material c;
  c.young = 1e9;
  c.poisson = 0.25;
  c.friction_deg = 30;
  return c;
}

simplex_mesh<2> triangle(vec<2> a, vec<2> b, vec<2> c) {
  simplex_mesh<2> m;
  m.nodes = {a, b, c};
  m.cells = {{0, 1, 2}};
  return m;
}

const char* good_msh = R"($MeshFormat
4.1 0 8
$EndMeshFormat
$Entities
0 0 1 0
1 0 0 0 1 1 0 0 0
$EndEntities
$Nodes
1 3 1 3
2 1 0 3
1
2
3
0 0 0
1 0 0
0 1 0
$EndNodes
$Elements
1 1 1 1
2 1 2 1
1 1 2 3
$EndElements
)";

const char* good_data = R"(LAMMPS data file

1 atoms
1 atom types

0 4 xlo xhi
0 2 ylo yhi
-1 5 zlo zhi

Atoms # sphere

1 1 0.2 2500 1 1 0
)";

using bpcm::test::with;
void read_msh(const std::string& text) {
  std::istringstream in(text);
  (void)read_gmsh<2>(in, "bad.msh");
}
void read_data(const std::string& text) {
  std::istringstream in(text);
  (void)read_lammps_data(in, "bad.data");
}

struct bad_input {
  const char* what;
  std::function<void()> run;
  std::string message;  // expected part of the message (after "bpcm: ")
};
}  // namespace

TEST_CASE("the catalogue of bad inputs: every one is rejected with its bpcm: message") {
  const auto unit = structured_rectangle(vec<2>(0, 0), vec<2>(1, 1), 2, 2);
  std::vector<bad_input> catalogue = {
      {"density 0",
       [&] {
         model<soft_2d> m;
         m.add_block(unit, {0.0, mohr_coulomb_softening::params(rock())}, 0);
       },
       "body 0: density must be > 0, got 0"},
      {"negative density",
       [&] {
         model<soft_2d> m;
         m.add_block(unit, {-2500.0, mohr_coulomb_softening::params(rock())}, 0);
       },
       "body 0: density must be > 0, got -2500"},
      {"zero Young's modulus", [] { elastic_moduli::from_young_poisson(0.0, 0.25); },
       "elastic moduli: Young's modulus must be > 0, got 0"},
      {"negative bulk modulus", [] { elastic_moduli::from_bulk_shear(-1e9, 1e9); },
       "elastic moduli: bulk modulus must be > 0, got -1e+09"},
      {"Poisson's ratio 0.5", [] { elastic_moduli::from_young_poisson(1e9, 0.5); },
       "Poisson's ratio must be in (-1, 0.5), got 0.5"},
      {"Poisson's ratio -1", [] { elastic_moduli::from_young_poisson(1e9, -1.0); },
       "Poisson's ratio must be in (-1, 0.5), got -1"},
      {"friction angle 90",
       [] {
         auto p = rock();
         p.friction_deg = 90;
         mohr_coulomb_softening::params{p};
       },
       "mohr_coulomb_softening: friction angle must be in [0, 90) degrees, got 90"},
      {"negative friction angle",
       [] {
         auto p = rock();
         p.friction_deg = -5;
         mohr_coulomb_softening::params{p};
       },
       "friction angle must be in [0, 90) degrees, got -5"},
      {"dilation above friction",
       [] {
         auto p = rock();
         p.dilation_deg = 35;
         mohr_coulomb_softening::params{p};
       },
       "dilation angle must be in (-90, friction angle = 30] degrees, got 35"},
      {"negative cohesion",
       [] {
         auto p = rock();
         p.cohesion = -1;
         mohr_coulomb_softening::params{p};
       },
       "mohr_coulomb_softening: cohesion must be >= 0, got -1"},
      {"negative tensile strength",
       [] {
         auto p = rock();
         p.tension = -3;
         mohr_coulomb_softening::params{p};
       },
       "mohr_coulomb_softening: tensile strength must be >= 0, got -3"},
      {"contact friction angle 90",
       [] {
         auto c = contacts();
         c.friction_deg = 90;
         brittle_mohr_coulomb::from(c);
       },
       "contact material: friction angle must be in [0, 90) degrees, got 90"},
      {"negative bond strength",
       [] {
         auto c = contacts();
         c.tensile = -1;
         brittle_mohr_coulomb::from(c);
       },
       "contact material: tensile strength and cohesion must be >= 0, got -1 and 0"},
      {"zero particle radius",
       [] {
         model<soft_2d> m;
         m.add_particle(vec<2>(0, 0), 0.0, 2500.0, 0);
       },
       "particle 0 radius must be positive, got 0"},
      {"negative particle radius",
       [] {
         model<soft_2d> m;
         m.add_particle(vec<2>(0, 0), 0.1, 2500.0, 0);
         m.add_particle(vec<2>(1, 0), -0.1, 2500.0, 0);
       },
       "particle 1 radius must be positive, got -0.1"},
      {"zero particle density",
       [] {
         model<soft_2d> m;
         m.add_particle(vec<2>(0, 0), 0.1, 0.0, 0);
       },
       "particle 0 density must be positive, got 0"},
      {"inverted element",
       [] {
         model<soft_2d> m;
         m.add_block(triangle({0, 0}, {0, 1}, {1, 0}),
                     {2500.0, mohr_coulomb_softening::params(rock())}, 0);
       },
       "body 0: tri3 element 0 is inverted (signed area -0.5)"},
      {"degenerate element",
       [] {
         model<soft_2d> m;
         m.add_block(triangle({0, 0}, {1, 0}, {2, 0}),
                     {2500.0, mohr_coulomb_softening::params(rock())}, 0);
       },
       "body 0: tri3 element 0 is degenerate (signed area 0)"},
      {"dangling node id",
       [] {
         auto mesh = triangle({0, 0}, {1, 0}, {0, 1});
         mesh.cells[0][2] = 7;
         model<soft_2d> m;
         m.add_block(mesh, {2500.0, mohr_coulomb_softening::params(rock())}, 0);
       },
       "body 0: tri3 element 0 refers to node 7 but the mesh has 3 nodes"},
      {"negative contact material id",
       [&] {
         model<soft_2d> m;
         m.add_block(unit, {2500.0, mohr_coulomb_softening::params(rock())}, -1);
       },
       "add_block: contact material id must be >= 0, got -1"},
      {"time step above the stable limit",
       [&] {
         model<soft_2d> m;
         m.add_block(unit, {2500.0, mohr_coulomb_softening::params(rock())}, 0);
         m.set_contact(0, 0, brittle_mohr_coulomb::from(contacts()));
         m.set_time_step(1.0);
       },
       "time step 1 s exceeds the stable limit"},
      {"non-positive time step", [] { model<soft_2d>().set_time_step(-1e-3); },
       "time step must be positive, got -0.001"},
      {"missing contact parameters",
       [&] {
         model<soft_2d> m;
         m.add_block(unit, {2500.0, mohr_coulomb_softening::params(rock())}, 0);
         m.add_particle(vec<2>(0.5, 1.05), 0.1, 2500.0, 1);
         m.set_contact(0, 0, brittle_mohr_coulomb::from(contacts()));
         m.step();
       },
       "no contact parameters between contact materials 1 and 0 (call set_contact first)"},
      {"particles overlapping at the start",
       [] {
         model<soft_2d> m;
         m.set_contact(0, 0, brittle_mohr_coulomb::from(contacts()));
         m.add_particle(vec<2>(0, 0), 0.1, 2500.0, 0);
         m.add_particle(vec<2>(0.15, 0), 0.1, 2500.0, 0);
         check_initial_overlaps(m);
       },
       "particles 0 and 1 overlap by 0.05"},
      {"a particle sunk into a block at the start",
       [&] {
         model<soft_2d> m;
         m.add_block(unit, {2500.0, mohr_coulomb_softening::params(rock())}, 0);
         m.set_contact(0, 0, brittle_mohr_coulomb::from(contacts()));
         m.add_particle(vec<2>(0.3, 1.05), 0.1, 2500.0, 0);
         check_initial_overlaps(m, 0.2);
       },
       "particle 0 overlaps block element"},
      {"bond of a particle with itself",
       [] {
         model<soft_2d> m;
         m.add_particle(vec<2>(0, 0), 0.1, 2500.0, 0);
         m.bond(0, 0);
       },
       "bond: bad particle pair (0, 0) for 1 particles"},
      {"non-finite gravity",
       [] { model<soft_2d>().set_gravity(vec<2>(0, std::numeric_limits<double>::infinity())); },
       "gravity must be finite, got (  0 inf)"},
      {"Gmsh: element refers to a node that does not exist",
       [] { read_msh(with(good_msh, "1 1 2 3\n", "1 1 2 4\n")); },
       "bad.msh:21: element 1 refers to node 4, which $Nodes does not hold"},
      {"Gmsh: duplicate node tag", [] { read_msh(with(good_msh, "1\n2\n3\n", "1\n2\n2\n")); },
       "bad.msh:13: duplicate node tag 2"},
      {"Gmsh: coordinate is not a number", [] { read_msh(with(good_msh, "1 0 0\n", "1 x 0\n")); },
       "bad.msh:15: expected y (a finite number), got 'x'"},
      {"Gmsh: truncated file", [] { read_msh(with(good_msh, "$EndElements\n", "")); },
       "bad.msh:21: unexpected end of file, expected $EndElements"},
      {"LAMMPS data: negative diameter",
       [] { read_data(with(good_data, "1 1 0.2 2500", "1 1 -0.2 2500")); },
       "bad.data:12: atom 1 has diameter -0.2 (must be > 0)"},
      {"LAMMPS data: atom type outside the declared types",
       [] { read_data(with(good_data, "1 1 0.2 2500", "1 3 0.2 2500")); },
       "bad.data:12: atom 1 has type 3 outside 1..1"},
      {"checkpoint: truncated",
       [] {
         model<soft_2d> m;
         m.add_particle(vec<2>(0, 0), 0.1, 2500.0, 0);
         std::vector<unsigned char> bytes = checkpoint_bytes(m);
         bytes.resize(bytes.size() / 2);
         restore_checkpoint(m, bytes, "bad.bpcm");
       },
       "bad.bpcm: byte"},
      {"checkpoint: not a checkpoint",
       [] {
         model<soft_2d> m;
         const std::string text = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n-----------------";
         restore_checkpoint(m, std::vector<unsigned char>(text.begin(), text.end()), "mesh.msh");
       },
       "mesh.msh: byte 0: not a bpcm checkpoint"},
  };
  CHECK(catalogue.size() >= 20);
  for (const bad_input& bad : catalogue) {
    INFO("bad input: ", std::string(bad.what));
    std::string message;
    try {
      bad.run();
    } catch (const bpcm::error& e) {
      message = e.what();
    }
    INFO("message: ", message);
    CHECK(message.rfind("bpcm: ", 0) == 0);
    CHECK(message.find(bad.message) != std::string::npos);
  }
}
