// A 1000 x 500 x 300 µm hexahedral box in gmsh 4 (transfinite, recombined, extruded), with the six
// faces as named physical surfaces, and a corner point and an edge as named node sets (a physical
// point and a physical curve): the fixture of tests/geometry/mesh_file_test.cpp.
//   gmsh -3 -format msh41 box_gmsh.geo -o box_gmsh.msh
SetFactory("Built-in");
Point(1) = {0, 0, 0}; Point(2) = {1000, 0, 0}; Point(3) = {1000, 500, 0}; Point(4) = {0, 500, 0};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};
Transfinite Curve{1, 3} = 5; Transfinite Curve{2, 4} = 3;
Transfinite Surface{1}; Recombine Surface{1};
out[] = Extrude {0, 0, 300} { Surface{1}; Layers{2}; Recombine; };
// out[0] top, out[1] volume, out[2..5] the sides along lines 1..4 (y_min, x_max, y_max, x_min).
Physical Surface("z_min") = {1};
Physical Surface("z_max") = {out[0]};
Physical Surface("y_min") = {out[2]};
Physical Surface("x_max") = {out[3]};
Physical Surface("y_max") = {out[4]};
Physical Surface("x_min") = {out[5]};
Physical Volume("gel") = {out[1]};
Physical Point("origin") = {1};
Physical Curve("bottom_front_edge") = {1};
