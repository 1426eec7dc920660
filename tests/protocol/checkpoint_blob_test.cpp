// The checkpoint envelope (protocol/checkpoint_blob.hpp): round trip, and every refusal with its
// reason. The services' own state checks are tested with them (tests/mechanics, tests/growth).
#include <gtest/gtest.h>

#include <cmath>

#include "protocol/checkpoint_blob.hpp"

using namespace angio::checkpoint;
namespace v1 = ::angiocosim::v1;

namespace {

const Format kMechanics{"angio-mechanics", 3};

v1::MechanicsState sample_state() {
  v1::MechanicsState s;
  s.set_step(4);
  s.set_backend("finite_strain");
  s.set_solves(9);
  for (double v : {0.0, -0.0, 1e-300, 3.5, -2.25e7}) s.add_displacement(v);
  s.set_last_ramp(0.75);
  return s;
}

std::string refusal(const std::string& bytes, const Format& f = kMechanics) {
  v1::MechanicsState s;
  try {
    open(bytes, f, s);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(CheckpointBlob, Fnv1aMatchesTheReferenceVectors) {
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(fnv1a64("foobar"), 0x85944171f73967e8ull);
}

TEST(CheckpointBlob, RoundTripIsBitExactAndDeterministic) {
  const auto state = sample_state();
  const std::string bytes = seal(state, kMechanics);
  EXPECT_EQ(bytes, seal(state, kMechanics));
  v1::MechanicsState back;
  open(bytes, kMechanics, back);
  EXPECT_EQ(back.SerializeAsString(), state.SerializeAsString());
  EXPECT_TRUE(std::signbit(back.displacement(1)));  // -0 survives
  EXPECT_EQ(kMechanics.name(), "angio-mechanics/3");
}

TEST(CheckpointBlob, RefusesCorruptionOtherKindsAndVersionsWithTheReason) {
  const std::string bytes = seal(sample_state(), kMechanics);
  EXPECT_EQ(refusal(bytes), "");
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    std::string bad = bytes;
    bad[i] = char(bad[i] ^ 0x01);
    EXPECT_NE(refusal(bad), "") << "byte " << i;
  }
  std::string flipped = bytes;
  flipped[bytes.size() - 3] = char(flipped[bytes.size() - 3] ^ 0x40);  // inside the payload
  EXPECT_EQ(refusal(flipped), "checkpoint: checksum mismatch: the state is corrupt");
  EXPECT_EQ(refusal(bytes.substr(0, bytes.size() - 1)), "checkpoint: not a checkpoint (truncated or corrupt bytes)");
  EXPECT_EQ(refusal(seal(sample_state(), {"angio-mechanics", 2})),
            "checkpoint: format version 2, this build reads only angio-mechanics/3");
  EXPECT_EQ(refusal(bytes, {"angio-growth", 3}), "checkpoint: a 'angio-mechanics' state, this service reads 'angio-growth'");
}

TEST(CheckpointBlob, RequireFiniteNamesTheEntry) {
  auto s = sample_state();
  EXPECT_NO_THROW(require_finite(s.displacement(), "displacement"));
  s.set_displacement(3, std::nan(""));
  try {
    require_finite(s.displacement(), "displacement");
    ADD_FAILURE() << "NaN accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "checkpoint: displacement[3] is not finite");
  }
  EXPECT_THROW(require_finite(-INFINITY, "time"), std::invalid_argument);
}
