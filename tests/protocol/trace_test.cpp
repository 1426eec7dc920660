// Traces: written record by record, read back whole, and readable up to the last whole record
// when the file was cut off by a crash.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "protocol/trace.hpp"

using namespace angio::protocol;

namespace {
std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("angio-" + name + "-" + std::to_string(::getpid()) + ".pb")).string();
}

v1::Envelope solve(std::uint32_t step) {
  v1::Envelope e;
  e.set_protocol_version(kProtocolVersion);
  e.set_run_id("r");
  e.set_step(step);
  e.set_sequence(step + 1);
  for (int i = 0; i < 30; ++i) e.mutable_mechanics_solve()->add_phi(0.001 * i * step);
  e.mutable_timing()->set_wall_clock_unix(1000.0 + step);
  e.mutable_timing()->set_compute_seconds(0.1 * step);
  return e;
}

std::string write_trace(int records) {
  const std::string path = temp_path("trace" + std::to_string(records));
  v1::TraceHeader h;
  h.set_protocol_version(kProtocolVersion);
  h.set_config_yaml("run: {seed: 3}\n");
  h.set_build_id(build_id());
  h.set_seed(3);
  TraceWriter w(path, h);
  for (int i = 0; i < records; ++i) w.write("mechanics", v1::REQUEST, solve(i), 100, 1000.0 + i, 0);
  return path;
}
}  // namespace

TEST(Trace, RoundTripKeepsTimingApartFromPayload) {
  const auto path = write_trace(5);
  const Trace t = read_trace(path);
  EXPECT_TRUE(t.complete);
  EXPECT_EQ(t.header.seed(), 3u);
  EXPECT_EQ(t.header.config_yaml(), "run: {seed: 3}\n");
  ASSERT_EQ(t.records.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    const auto& r = t.records[i];
    EXPECT_EQ(r.channel(), "mechanics");
    EXPECT_DOUBLE_EQ(r.timing().compute_seconds(), 0.1 * i);
    const v1::Envelope payload = record_envelope(r);
    EXPECT_FALSE(payload.has_timing());
    EXPECT_EQ(payload.step(), std::uint32_t(i));
    v1::Envelope without = solve(i);
    without.clear_timing();
    EXPECT_EQ(r.envelope(), without.SerializeAsString());  // payload bytes independent of wall clock
    EXPECT_DOUBLE_EQ(record_envelope(r, true).timing().wall_clock_unix(), 1000.0 + i);
  }
  std::filesystem::remove(path);
}

TEST(Trace, CutOffLastRecordReadsEveryWholeRecord) {
  const auto path = write_trace(6);
  const auto full = std::filesystem::file_size(path);
  const Trace whole = read_trace(path);
  // Cut at every byte inside the last record: five whole records remain each time.
  const std::size_t last_start = whole.bytes_read - (whole.records.back().ByteSizeLong() + 1);
  for (std::size_t cut = last_start + 1; cut < full; cut += 7) {
    std::filesystem::copy_file(path, path + ".cut", std::filesystem::copy_options::overwrite_existing);
    std::filesystem::resize_file(path + ".cut", cut);
    const Trace t = read_trace(path + ".cut");
    EXPECT_FALSE(t.complete) << cut;
    ASSERT_EQ(t.records.size(), 5u) << cut;
    EXPECT_NE(t.problem.find("record 6"), std::string::npos) << t.problem;
    EXPECT_EQ(record_envelope(t.records[4]).step(), 4u);
  }
  std::filesystem::remove(path + ".cut");
  std::filesystem::remove(path);
}

TEST(Trace, RejectsFilesThatAreNotTraces) {
  const auto path = temp_path("nottrace");
  std::ofstream(path) << "hello world";
  EXPECT_THROW(read_trace(path), std::runtime_error);
  EXPECT_THROW(read_trace(path + ".missing"), std::runtime_error);
  std::filesystem::remove(path);
}
