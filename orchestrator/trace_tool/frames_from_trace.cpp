#include "orchestrator/trace_tool/frames_from_trace.hpp"

#include <memory>
#include <optional>
#include <stdexcept>

#include "orchestrator/observers/frames.hpp"
#include "orchestrator/output/vessel_frame.hpp"
#include "protocol/mesh_codec.hpp"
#include "protocol/network_reference.hpp"

namespace angio::trace_tool {

namespace {

namespace v1 = ::angiocosim::v1;

struct PendingFrame {
  double time = 0;
  v1::GrowthReply growth;
};

v1::GrowthReply with_network(v1::GrowthReply reply, const std::string& run_dir) {
  if (!reply.has_network_reference()) return reply;
  const std::string file = reply.network_reference().file();
  protocol::restore_network(reply, orchestrator::read_vessel_frame(run_dir + "/" + file));
  return reply;
}

}  // namespace

std::size_t rebuild_frames(const protocol::Trace& trace, const std::string& run_dir, const std::string& out_dir) {
  std::unique_ptr<orchestrator::FrameWriter> writer;
  v1::MechanicsReply latest_solve;
  std::optional<PendingFrame> pending;
  double time_end = 0;
  const auto flush = [&] {
    if (pending) writer->write(pending->time, pending->growth, latest_solve);
    pending.reset();
  };
  for (const auto& record : trace.records) {
    const v1::Envelope e = protocol::record_envelope(record);
    if (e.has_init() && e.init().section_case() == v1::Init::kGrowth)
      writer = std::make_unique<orchestrator::FrameWriter>(out_dir, protocol::from_proto(e.init().mesh()),
                                                           e.init().growth().vessel_radius());
    if (e.has_growth_step()) {
      flush();  // the previous step's solves are all in: its frame is complete
      time_end = e.growth_step().time_end();
    }
    if (e.has_mechanics_reply()) latest_solve = e.mechanics_reply();
    if (e.has_growth_reply() && (e.growth_reply().has_network() || e.growth_reply().has_network_reference())) {
      if (!writer) throw std::runtime_error("trace: a network before the growth Init");
      pending = PendingFrame{time_end, with_network(e.growth_reply(), run_dir)};
    }
  }
  flush();
  return writer ? writer->frames() : 0;
}

}  // namespace angio::trace_tool
