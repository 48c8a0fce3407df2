// A 2 m x 1 m rectangle split at x = 1.2 into two materials, with the bottom edge and the top
// edge tagged for boundary conditions. Mesh: gmsh -2 -format msh41 two_materials.geo
lc = 0.25;
Point(1) = {0, 0, 0, lc};
Point(2) = {1.2, 0, 0, lc};
Point(3) = {2, 0, 0, lc};
Point(4) = {2, 1, 0, lc};
Point(5) = {1.2, 1, 0, lc};
Point(6) = {0, 1, 0, lc};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 5};
Line(5) = {5, 6};
Line(6) = {6, 1};
Line(7) = {2, 5};
// The left loop is drawn clockwise on purpose: Gmsh then writes clockwise triangles there,
// which the reader must reorder.
Curve Loop(1) = {6, 1, 7, 5};
Curve Loop(2) = {2, 3, 4, -7};
Plane Surface(1) = {-1};
Plane Surface(2) = {2};
Physical Surface("rock", 1) = {1};
Physical Surface("soil", 2) = {2};
Physical Curve("base", 11) = {1, 2};
Physical Curve("top", 12) = {4, 5};
Physical Point("anchor", 21) = {1};
