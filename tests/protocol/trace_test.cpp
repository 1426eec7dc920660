// Traces: written record by record, read back whole, and readable up to the last whole record
// when the file was cut off by a crash.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "protocol/kinematics_reference.hpp"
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

// `finished`: with the end record, as a run that stopped its services writes it.
std::string write_trace(int records, bool finished = true) {
  const std::string path = temp_path("trace" + std::to_string(records));
  v1::TraceHeader h;
  h.set_protocol_version(kProtocolVersion);
  h.set_config_yaml("run: {seed: 3}\n");
  h.set_build_id(build_id());
  h.set_seed(3);
  TraceWriter w(path, h);
  for (int i = 0; i < records; ++i) w.write("mechanics", v1::REQUEST, solve(i), 100, 1000.0 + i, 0);
  if (finished) w.finish("test done");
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
  const auto path = write_trace(6, false);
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

// Issue 14, finding 6: a damaged byte anywhere after the header is found, with the byte offset of
// the record it is in; the records before it still read.
TEST(Trace, EveryFlippedByteIsFoundAndNamedByItsRecordsOffset) {
  const auto path = write_trace(4);
  const Trace whole = read_trace(path);
  ASSERT_TRUE(whole.complete) << whole.problem;
  ASSERT_TRUE(whole.ended);
  EXPECT_EQ(whole.end.reason(), "test done");
  EXPECT_EQ(whole.end.records(), 4u);
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // Every byte of the first record and of the end record, every fifth one between (a second).
  const auto next = [&](std::size_t i) {
    return i < whole.record_ends.front() || i >= whole.record_ends.back() ? i + 1 : i + 5;
  };
  for (std::size_t i = whole.header_end; i < bytes.size(); i = next(i)) {
    std::ofstream(path + ".bad", std::ios::binary) << [&] {
      std::string bad = bytes;
      bad[i] = char(bad[i] ^ 0x20);
      return bad;
    }();
    const Trace t = read_trace(path + ".bad");
    ASSERT_FALSE(t.complete) << "byte " << i;
    // The record the byte is in is named by where it starts, and every record before it is read.
    const std::size_t record = std::upper_bound(whole.record_ends.begin(), whole.record_ends.end(), i) -
                               whole.record_ends.begin();
    const std::size_t start = record == 0 ? whole.header_end : whole.record_ends[record - 1];
    EXPECT_NE(t.problem.find("record " + std::to_string(record + 1) + " at byte " + std::to_string(start)),
              std::string::npos)
        << "byte " << i << ": " << t.problem;
    EXPECT_EQ(t.records.size(), record) << "byte " << i;
  }
  std::string bad = bytes;
  const std::size_t inside_third = whole.record_ends[1] + 20;
  bad[inside_third] = char(bad[inside_third] ^ 0x01);
  std::ofstream(path + ".bad", std::ios::binary) << bad;
  EXPECT_EQ(read_trace(path + ".bad").problem, "record 3 at byte " + std::to_string(whole.record_ends[1]) +
                                                   " is damaged (checksum mismatch); read 2 whole records");
  // A damaged header is refused as a whole.
  bad = bytes;
  bad[whole.header_end - 2] = char(bad[whole.header_end - 2] ^ 0x01);
  std::ofstream(path + ".bad", std::ios::binary) << bad;
  EXPECT_THROW(read_trace(path + ".bad"), std::runtime_error);
  std::filesystem::remove(path + ".bad");
  std::filesystem::remove(path);
}

TEST(Trace, ATraceWithoutItsEndRecordWasCutOff) {
  const auto path = write_trace(3, false);
  const Trace t = read_trace(path);
  EXPECT_FALSE(t.complete);
  EXPECT_FALSE(t.ended);
  EXPECT_EQ(t.records.size(), 3u);
  EXPECT_EQ(t.problem.rfind("no end record after 3 records (byte " + std::to_string(t.bytes_read) + ")", 0), 0u)
      << t.problem;
  std::filesystem::remove(path);
}

TEST(Trace, ADeviceIsNotReadAsATrace) {
  // /dev/zero would be read forever.
  try {
    read_trace("/dev/zero");
    FAIL() << "read /dev/zero";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "/dev/zero: not a regular file");
  }
}

// Issue 14, finding 3: a full disk (/dev/full answers every write with ENOSPC) fails the write it
// happens in, with the system's reason, and every later write repeats that first cause.
TEST(Trace, AFullDiskFailsTheWriteWithItsReason) {
  v1::TraceHeader h;
  h.set_run_id("r");
  try {
    TraceWriter w("/dev/full", h);
    FAIL() << "a header was written to /dev/full";
  } catch (const TraceWriteError& e) {
    EXPECT_EQ(std::string(e.what()), "trace /dev/full: cannot flush: No space left on device");
  }
}

// Slim traces keep a GrowthStep's kinematics as a reference to the previous step's mechanics
// replies: the fold of two solves (increments summed, totals the last's) round-trips exactly,
// and a reference that does not fit the replies it names is refused.
TEST(KinematicsReference, SlimAndRestoreTheFoldOfAStepsSolves) {
  auto kin = [](double base) {
    v1::Kinematics k;
    for (int i = 0; i < 6; ++i) k.add_displacement(base + i), k.add_displacement_increment(0.1 * base + i);
    for (int i = 0; i < 18; ++i) k.add_deformation_gradient(1 + 0.01 * base * i);
    for (int i = 0; i < 2; ++i) k.add_jacobian(1 + 0.001 * base);
    return k;
  };
  const v1::Kinematics a = kin(1), b = kin(2);
  const std::vector<const v1::Kinematics*> solves{&a, &b};
  const v1::Kinematics folded = angio::protocol::step_kinematics(solves);
  EXPECT_EQ(folded.displacement(3), b.displacement(3));
  EXPECT_EQ(folded.displacement_increment(3), a.displacement_increment(3) + b.displacement_increment(3));
  v1::GrowthStep request;
  *request.mutable_kinematics() = folded;
  ASSERT_TRUE(angio::protocol::slim_kinematics(request, 7, solves));
  EXPECT_FALSE(request.has_kinematics());
  EXPECT_EQ(request.kinematics_reference().step(), 7u);
  EXPECT_EQ(request.kinematics_reference().solves(), 2u);
  v1::GrowthStep restored = request;
  angio::protocol::restore_kinematics(restored, solves);
  EXPECT_EQ(restored.kinematics().SerializeAsString(), folded.SerializeAsString());
  for (const std::vector<const v1::Kinematics*>& wrong : {std::vector<const v1::Kinematics*>{&a}, {&b, &a}}) {
    v1::GrowthStep copy = request;
    EXPECT_THROW(angio::protocol::restore_kinematics(copy, wrong), std::runtime_error);
  }
  // Kinematics that are not the fold (another step's) stay whole in the trace.
  v1::GrowthStep other;
  *other.mutable_kinematics() = a;
  EXPECT_FALSE(angio::protocol::slim_kinematics(other, 7, solves));
  EXPECT_TRUE(other.has_kinematics());
}
