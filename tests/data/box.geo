// A 1 m x 0.5 m x 0.4 m box with its bottom face tagged. Mesh: gmsh -3 -format msh41 box.geo
SetFactory("Built-in");
lc = 0.2;
Point(1) = {0, 0, 0, lc};
Point(2) = {1, 0, 0, lc};
Point(3) = {1, 0.5, 0, lc};
Point(4) = {0, 0.5, 0, lc};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
out[] = Extrude {0, 0, 0.4} { Surface{1}; };
Physical Volume("block", 5) = {out[1]};
Physical Surface("bottom", 7) = {1};
Physical Surface("top", 8) = {out[0]};
