#pragma once
// The growth service's protocol layer: v1 request envelopes -> GrowthModel calls -> reply bodies.
// No sockets here (main.cpp hands this class to protocol::run_service), so it is tested directly.
//
// Call order (docs/protocol.md): Init once, then GrowthStep / Checkpoint / Restore in any order,
// then Shutdown. Failure rules: every problem is a protocol::ProtocolError with its code —
// NOT_INITIALISED before Init, UNEXPECTED_MESSAGE for a second Init or a body this service does
// not take, INVALID_ARGUMENT for bad config values ("growth.<field>: reason"), sizes, times or
// checkpoints. A failed request leaves the state as it was.
#include <map>
#include <memory>
#include <string>

#include "growth_service/growth_model.hpp"
#include "protocol/envelope.hpp"

namespace angio::growth {

namespace v1 = ::angiocosim::v1;

inline constexpr const char* kCheckpointFormat = "angio-growth/2";  // kind/kCheckpointVersion

// v1::GrowthConfig -> GrowthParameters, validated. Values are taken as given (the orchestrator
// sends protocol::default_growth_config() overlaid by the user's YAML); only absent sub-messages
// (growth_curve, density_scale), an empty alignment_region and UNSPECIFIED enums mean "default".
GrowthParameters parameters_from_proto(const v1::GrowthConfig& config);

// Boundary list -> kind per face set: FREE = construct boundary, SYMMETRY/FIXED = mesh boundary.
// Face sets that are not listed are mesh boundaries (a tip never grows out of the gel).
std::map<std::string, BoundaryKind> boundary_from_proto(
    const google::protobuf::RepeatedPtrField<v1::BoundaryCondition>& list, const geometry::HexMesh& mesh);

Kinematics kinematics_from_proto(const v1::Kinematics& k);
v1::GrowthStatistics statistics_to_proto(const GrowthStatistics& s);
v1::VesselNetwork network_to_proto(const NetworkArrays& n);

class GrowthService {
 public:
  // Returns an envelope with only the body set (the host fills the header).
  v1::Envelope handle(const v1::Envelope& request);
  const GrowthModel* model() const { return model_.get(); }

 private:
  v1::Envelope init(const v1::Init& init);
  v1::Envelope growth_step(const v1::Envelope& request);
  v1::Envelope checkpoint() const;
  v1::Envelope restore(const v1::Restore& restore);
  GrowthModel& require_model() const;

  std::unique_ptr<GrowthModel> model_;
  std::uint32_t last_step_ = 0;  // envelope step of the last GrowthStep (stored in checkpoints)
};

}  // namespace angio::growth
