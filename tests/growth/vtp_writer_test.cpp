// The .vtp writer, read back: counts, coordinates, connectivity and cell arrays survive exactly.
#include "growth_service/vtp_writer.hpp"

#include "growth_service/growth_model.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>

namespace angio::growth {
namespace {

// The numbers inside the DataArray called `name` (or the first one after `tag`).
std::vector<double> array_values(const std::string& xml, const std::string& header_part) {
  const auto start = xml.find(header_part);
  if (start == std::string::npos) return {};
  const auto open = xml.find('>', start) + 1, close = xml.find("</DataArray>", open);
  std::istringstream s(xml.substr(open, close - open));
  std::vector<double> v;
  for (double x; s >> x;) v.push_back(x);
  return v;
}

TEST(VtpWriter, RoundTripsThroughTheXml) {
  const std::vector<double> pts{0, 0, 0, 1.25, 2.5, -3.0000000000000004, 1e-17, 7, 8};
  const std::vector<std::uint32_t> segs{0, 1, 1, 2};
  const std::vector<CellArray> cells{{"vessel_id", {3, 4}}, {"age", {0.5, 1.0 / 3}}, {"angle", {0, 90}}};
  const std::string path = ::testing::TempDir() + "/net.vtp";
  write_vtp(path, pts, segs, cells, 2.75);
  std::ifstream f(path);
  const std::string xml((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  EXPECT_NE(xml.find("type=\"PolyData\""), std::string::npos);
  EXPECT_NE(xml.find("NumberOfPoints=\"3\""), std::string::npos);
  EXPECT_NE(xml.find("NumberOfLines=\"2\""), std::string::npos);
  EXPECT_EQ(array_values(xml, "NumberOfComponents=\"3\""), pts);
  EXPECT_EQ(array_values(xml, "Name=\"connectivity\""), std::vector<double>({0, 1, 1, 2}));
  EXPECT_EQ(array_values(xml, "Name=\"offsets\""), std::vector<double>({2, 4}));
  EXPECT_EQ(array_values(xml, "Name=\"age\""), cells[1].values);
  EXPECT_EQ(array_values(xml, "Name=\"vessel_id\""), cells[0].values);
  EXPECT_EQ(array_values(xml, "Name=\"TimeValue\""), std::vector<double>({2.75}));
  std::remove(path.c_str());
}

TEST(VtpWriter, WritesAGrownNetwork) {
  GrowthParameters p;
  p.fragment_count = 20;
  GrowthModel m(geometry::make_box_mesh(Vec3(0, 0, 0), Vec3(500, 500, 500), {2, 2, 2}), {}, p, 4);
  m.initialise();
  m.grow(0, 0.8);
  const std::string path = ::testing::TempDir() + "/grown.vtp";
  write_network_vtp(path, m.network_arrays(), m.time());
  std::ifstream f(path);
  const std::string xml((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const auto n = m.network_arrays();
  EXPECT_EQ(array_values(xml, "NumberOfComponents=\"3\""), n.points);
  const auto angle = array_values(xml, "Name=\"angle_to_x_deg\"");
  ASSERT_EQ(angle.size(), n.segments.size() / 2);
  for (double a : angle) EXPECT_TRUE(a >= 0 && a <= 90);
  const auto age = array_values(xml, "Name=\"age\"");
  EXPECT_EQ(age.front(), 0.8);  // the seeded fragments, grown at day 0
  EXPECT_EQ(age.back(), 0.0);   // grown in the last step
  std::remove(path.c_str());
}

TEST(VtpWriter, RejectsInconsistentInput) {
  EXPECT_THROW(vtp_text({0, 0}, {}, {}, 0), std::invalid_argument);
  EXPECT_THROW(vtp_text({0, 0, 0}, {0, 1}, {}, 0), std::invalid_argument);
  EXPECT_THROW(vtp_text({0, 0, 0, 1, 1, 1}, {0, 1}, {{"a", {1, 2}}}, 0), std::invalid_argument);
  EXPECT_THROW(write_vtp("/nonexistent-dir/x.vtp", {}, {}, {}, 0), std::runtime_error);
}

}  // namespace
}  // namespace angio::growth
