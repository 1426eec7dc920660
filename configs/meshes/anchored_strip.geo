// Half of a gel strip held by two anchors, like a gel cast over two anchoring pads: 6000 × 2000 ×
// 1000 µm, of which the half y >= 0 is meshed (the plane y = 0 is a symmetry plane, named y_min
// like the box's face). The pads are the bottom's two ends (1000 µm each, x <= -2000 and
// x >= 2000); the rest of the bottom, the top, the sides and the ends are free. Hex8 of about
// 333 µm: transfinite lines extruded into surfaces and volumes; the named surfaces are picked by
// their bounding boxes.
//   gmsh -3 -format msh41 configs/meshes/anchored_strip.geo -o configs/meshes/anchored_strip.msh
SetFactory("Built-in");
L = 3000; pad = 1000; w = 1000; h = 1000; e = 1;   // half-length, pad length, half-width, height (µm)
Point(1) = {-L, 0, 0}; Point(2) = {-L + pad, 0, 0}; Point(3) = {L - pad, 0, 0}; Point(4) = {L, 0, 0};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4};
Transfinite Curve{1, 3} = 4; Transfinite Curve{2} = 13;
Extrude {0, w, 0} { Curve{1, 2, 3}; Layers{3}; Recombine; }
Extrude {0, 0, h} { Surface{:}; Layers{3}; Recombine; }
Physical Surface("anchor_left") = Surface In BoundingBox{-L - e, -e, -e, -L + pad + e, w + e, e};
Physical Surface("anchor_right") = Surface In BoundingBox{L - pad - e, -e, -e, L + e, w + e, e};
Physical Surface("bottom") = Surface In BoundingBox{-L + pad - e, -e, -e, L - pad + e, w + e, e};
Physical Surface("top") = Surface In BoundingBox{-L - e, -e, h - e, L + e, w + e, h + e};
Physical Surface("y_min") = Surface In BoundingBox{-L - e, -e, -e, L + e, e, h + e};
Physical Surface("y_max") = Surface In BoundingBox{-L - e, w - e, -e, L + e, w + e, h + e};
Physical Surface("x_min") = Surface In BoundingBox{-L - e, -e, -e, -L + e, w + e, h + e};
Physical Surface("x_max") = Surface In BoundingBox{L - e, -e, -e, L + e, w + e, h + e};
Physical Volume("gel") = Volume{:};
