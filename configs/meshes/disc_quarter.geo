// A quarter of a gel disc cast in a well: radius 3000 µm, 1000 µm thick, as an O-grid of hex8
// (a square core and two curved blocks, transfinite and recombined, extruded in 4 layers). The
// gel is attached to the well's floor (bottom) and free at its top and rim; the cut planes x = 0
// and y = 0 are symmetry planes, named x_min and y_min like the box's faces so that the tools
// that mirror a run (tools/full_gel_figure.py) know them.
//   gmsh -3 -format msh41 configs/meshes/disc_quarter.geo -o configs/meshes/disc_quarter.msh
// The same quarter turned about its axis by `turn` degrees, its cut planes then named cut_a (was
// y = 0) and cut_b (was x = 0), tilted planes for the symmetry of any orientation:
//   gmsh -3 -format msh41 -setnumber turn 30 configs/meshes/disc_quarter.geo -o configs/meshes/disc_quarter_turned.msh
SetFactory("Built-in");
If (!Exists(turn))
  turn = 0;
EndIf
R = 3000; a = 1400; h = 1000;   // radius, half-width of the square core, thickness (µm)
n = 6; m = 6; layers = 4;       // core edge, radial and through-thickness divisions
Point(1) = {0, 0, 0}; Point(2) = {a, 0, 0}; Point(3) = {a, a, 0}; Point(4) = {0, a, 0};
Point(5) = {R, 0, 0}; Point(6) = {R * Cos(Pi / 4), R * Sin(Pi / 4), 0}; Point(7) = {0, R, 0};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Line(5) = {2, 5}; Circle(6) = {5, 1, 6}; Line(7) = {6, 3}; Circle(8) = {6, 1, 7}; Line(9) = {7, 4};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};
Curve Loop(2) = {5, 6, 7, -2}; Plane Surface(2) = {2};
Curve Loop(3) = {-7, 8, 9, -3}; Plane Surface(3) = {3};
Transfinite Curve{1, 2, 3, 4, 6, 8} = n + 1; Transfinite Curve{5, 7, 9} = m + 1;
Transfinite Surface{1, 2, 3}; Recombine Surface{1, 2, 3};
out[] = Extrude {0, 0, h} { Surface{1, 2, 3}; Layers{layers}; Recombine; };
// Per surface: its top, its volume, then the sides along its loop's curves, in order:
// surface 1 -> out[0..5] (sides of 1, 2, 3, 4), 2 -> out[6..11] (5, 6, 7, 2), 3 -> out[12..17] (7, 8, 9, 3).
If (turn != 0)
  Rotate {{0, 0, 1}, {0, 0, 0}, turn * Pi / 180} { Volume{out[1], out[7], out[13]}; }
EndIf
Physical Surface("bottom") = {1, 2, 3};
Physical Surface("top") = {out[0], out[6], out[12]};
Physical Surface("rim") = {out[9], out[15]};
If (turn == 0)
  Physical Surface("y_min") = {out[2], out[8]};
  Physical Surface("x_min") = {out[5], out[16]};
Else
  Physical Surface("cut_a") = {out[2], out[8]};
  Physical Surface("cut_b") = {out[5], out[16]};
EndIf
Physical Volume("gel") = {out[1], out[7], out[13]};
