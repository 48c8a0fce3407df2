// A small 2D slope for examples/gmsh_slope (docs/examples/gmsh_slope.md): a fixed bed with a 31°
// sliding surface and a back wall, a wedge of soil on it, two rock blocks in the soil and three
// monitor points. Units: metres; x to the right, y up. Mesh it with
//
//   gmsh -2 -format msh41 slope.geo -o slope.msh
//
// The physical group names are the convention the scene builder reads: "bed:<material>" (held
// fixed), "rock:<material>" (deformable blocks, one body per connected piece), "soil:<material>"
// (packed with particles; its triangles only define the region) and "monitor:<name>" points.
// The materials are in slope.materials next to this file.

bed_size = 3.0;   // element size of the bed (fixed: its elements cost little)
soil_size = 2.0;  // the soil's triangles only outline the region to pack
rock_size = 0.6;  // element size of the rock blocks

// Bed: back wall x in [-3, 0] up to y = 32, the sliding surface from (0, 24) down to (40, 0),
// a run-out floor from x = 40 to 75, 3 m thick.
Point(1) = {-3, -3, 0, bed_size};
Point(2) = {75, -3, 0, bed_size};
Point(3) = {75, 0, 0, bed_size};
Point(4) = {40, 0, 0, soil_size};
Point(5) = {0, 24, 0, soil_size};
Point(6) = {0, 32, 0, bed_size};
Point(7) = {-3, 32, 0, bed_size};
// Soil: from the sliding surface up to the ground surface (0, 30)–(46, 0).
Point(8) = {46, 0, 0, soil_size};
Point(9) = {0, 30, 0, soil_size};

Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 8};
Line(4) = {8, 4};
Line(5) = {4, 5};
Line(6) = {5, 9};
Line(7) = {9, 6};
Line(8) = {6, 7};
Line(9) = {7, 1};
Line(10) = {9, 8};  // ground surface

// Two rock blocks, 3 m along the slope and 2 m across it, centred at x = 12 and x = 26 midway
// between the sliding surface and the ground surface.
c = Cos(31 * Pi / 180);
s = Sin(31 * Pi / 180);
For k In {0 : 1}
  xc = 12 + 14 * k;
  yc = 0.5 * ((24 - 0.6 * xc) + (30 - 30 / 46 * xc));
  p = newp;
  Point(p) = {xc - 1.5 * c - 1.0 * s, yc + 1.5 * s - 1.0 * c, 0, rock_size};
  Point(p + 1) = {xc + 1.5 * c - 1.0 * s, yc - 1.5 * s - 1.0 * c, 0, rock_size};
  Point(p + 2) = {xc + 1.5 * c + 1.0 * s, yc - 1.5 * s + 1.0 * c, 0, rock_size};
  Point(p + 3) = {xc - 1.5 * c + 1.0 * s, yc + 1.5 * s + 1.0 * c, 0, rock_size};
  l = newl;
  Line(l) = {p, p + 1};
  Line(l + 1) = {p + 1, p + 2};
  Line(l + 2) = {p + 2, p + 3};
  Line(l + 3) = {p + 3, p};
  rock_loop[k] = 200 + k;
  Curve Loop(rock_loop[k]) = {l, l + 1, l + 2, l + 3};
  rock[k] = 200 + k;
  Plane Surface(rock[k]) = {rock_loop[k]};
  // A monitor at the block's centre: a mesh node, since the point is embedded in the surface.
  centre[k] = newp;
  Point(centre[k]) = {xc, yc, 0, rock_size};
  Point{centre[k]} In Surface{rock[k]};
EndFor

Curve Loop(100) = {1, 2, 3, 4, 5, 6, 7, 8, 9};
Plane Surface(100) = {100};
Curve Loop(101) = {5, 6, 10, 4};
Plane Surface(101) = {101, rock_loop[0], rock_loop[1]};
// A monitor in the soil near the toe.
toe = newp;
Point(toe) = {40, 2, 0, soil_size};
Point{toe} In Surface{101};

Physical Surface("bed:bedrock") = {100};
Physical Surface("rock:limestone") = {rock[0], rock[1]};
Physical Surface("soil:soil") = {101};
Physical Point("monitor:P1") = {centre[0]};
Physical Point("monitor:P2") = {centre[1]};
Physical Point("monitor:P3") = {toe};
