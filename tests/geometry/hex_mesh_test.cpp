// The structured box mesh: counts, exact volume, face sets with outward normals.
#include <gtest/gtest.h>

#include "geometry/hex_mesh.hpp"

using namespace angio::geometry;

TEST(BoxMesh, CountsAndVolume) {
  HexMesh m = make_box_mesh(Vec3(0, 0, 0), Vec3(10250, 2750, 1500), {28, 7, 4});
  EXPECT_EQ(m.element_count(), 784u);
  EXPECT_EQ(m.node_count(), 29u * 8u * 5u);
  double v = 0;
  for (std::size_t e = 0; e < m.element_count(); ++e) v += hex8_volume(m.element_coordinates(e));
  EXPECT_NEAR(v, 10250.0 * 2750 * 1500, 1e-9 * v);
  EXPECT_NO_THROW(validate(m));
}

TEST(BoxMesh, FaceSetsLieOnTheirPlanesWithOutwardQuads) {
  HexMesh m = make_box_mesh(Vec3(-1, 0, 2), Vec3(3, 1, 5), {4, 3, 2});
  ASSERT_EQ(m.face_sets.size(), 6u);
  for (const auto& f : m.face_sets) {
    const int ax = f.normal_axis;
    for (auto n : f.nodes) EXPECT_EQ(m.nodes[n](ax), f.plane_coordinate) << f.name;
    const double sign = f.name.ends_with("max") ? 1.0 : -1.0;
    for (const auto& q : f.quads) {
      const Vec3 a = m.nodes[q[1]] - m.nodes[q[0]], b = m.nodes[q[3]] - m.nodes[q[0]];
      EXPECT_GT(sign * a.cross(b)(ax), 0) << f.name;
    }
    const int a1 = (ax + 1) % 3, a2 = (ax + 2) % 3;
    EXPECT_EQ(f.quads.size(), std::size_t(m.divisions[a1] * m.divisions[a2]));
  }
}

TEST(BoxMesh, RejectsBadInput) {
  EXPECT_THROW(make_box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1), {0, 1, 1}), std::invalid_argument);
  HexMesh m = make_box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1), {1, 1, 1});
  std::swap(m.elements[0][0], m.elements[0][6]);  // turns the element inside out
  EXPECT_THROW(validate(m), std::invalid_argument);
}

// A face set's plane: the axis plane of a box face; for a turned box, the turned plane (normal
// outward, from the quads); none for a set that bends round a corner.
TEST(FaceSetPlane, AxisTurnedAndBent) {
  using namespace angio::geometry;
  HexMesh m = make_box_mesh({0, 0, 0}, {3, 2, 1}, {3, 2, 1});
  auto p = face_set_plane(m, *m.find_face_set("x_max"));
  ASSERT_TRUE(p);
  EXPECT_EQ(p->normal, Vec3(1, 0, 0));
  EXPECT_EQ(p->offset, 3.0);
  const Mat3 r = Eigen::AngleAxisd(0.4, Vec3(1, 1, 0).normalized()).toRotationMatrix();
  for (auto& x : m.nodes) x = r * x;
  for (auto& f : m.face_sets) f.normal_axis = -1;
  p = face_set_plane(m, *m.find_face_set("y_min"));
  ASSERT_TRUE(p);
  EXPECT_LT((p->normal - r * Vec3(0, -1, 0)).norm(), 1e-14);  // outward
  EXPECT_NEAR(p->offset, 0.0, 1e-14);
  EXPECT_TRUE(same_plane(*p, Plane{-p->normal, -p->offset}));
  EXPECT_FALSE(same_plane(*p, Plane{p->normal, p->offset + 1e-3}));
  FaceSet bent = *m.find_face_set("x_max");
  const FaceSet& top = *m.find_face_set("z_max");
  bent.nodes.insert(bent.nodes.end(), top.nodes.begin(), top.nodes.end());
  bent.quads.insert(bent.quads.end(), top.quads.begin(), top.quads.end());
  EXPECT_FALSE(face_set_plane(m, bent));
}
