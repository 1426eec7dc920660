#include "orchestrator/trace_tool/replay.hpp"

#include <iomanip>

#include "protocol/kinematics_reference.hpp"
#include "protocol/network_reference.hpp"

namespace angio::trace_tool {

namespace {

// A slim trace's GrowthStep names the mechanics replies of a step, recorded before it (just
// before: the scan goes back until an earlier step's mechanics record): their fold is its
// kinematics.
void restore_kinematics(const protocol::Trace& trace, std::size_t before, v1::GrowthStep& request) {
  const std::uint32_t step = request.kinematics_reference().step();
  std::vector<v1::Kinematics> kept;  // latest first
  for (std::size_t j = before; j-- > 0;) {
    const auto& r = trace.records[j];
    if (r.channel() != "mechanics") continue;
    v1::Envelope e = protocol::record_envelope(r);
    if (e.step() < step) break;
    if (r.direction() == v1::REPLY && e.has_mechanics_reply() && e.step() == step)
      kept.push_back(std::move(*e.mutable_mechanics_reply()->mutable_kinematics()));
  }
  std::vector<const v1::Kinematics*> solves;
  for (auto k = kept.rbegin(); k != kept.rend(); ++k) solves.push_back(&*k);
  protocol::restore_kinematics(request, solves);
}

}  // namespace

ReplayResult replay(const protocol::Trace& trace, const std::string& channel, protocol::ServiceClient& client,
                    const Tolerance& tol) {
  ReplayResult result;
  const auto& records = trace.records;
  for (std::size_t i = 0; i < records.size(); ++i) {
    if (records[i].channel() != channel || records[i].direction() != v1::REQUEST) continue;
    v1::Envelope request = protocol::record_envelope(records[i]);
    if (request.growth_step().has_kinematics_reference()) {
      try {
        restore_kinematics(trace, i, *request.mutable_growth_step());
      } catch (const std::exception& e) {
        result.failure = "request " + std::to_string(result.requests + 1) + " (growth_step, step " +
                         std::to_string(request.step()) + "): " + e.what();
        return result;
      }
    }
    // The recorded answer is the next record on the same channel.
    std::size_t j = i + 1;
    while (j < records.size() && records[j].channel() != channel) ++j;
    const bool recorded_reply = j < records.size() && records[j].direction() == v1::REPLY;
    ++result.requests;
    v1::Envelope reply;
    try {
      reply = client.call(request, request.step(), request.iteration());
    } catch (const protocol::RemoteError& e) {
      reply.set_step(request.step());
      *reply.mutable_error() = e.error();
    } catch (const std::exception& e) {
      result.failure = "request " + std::to_string(result.requests) + " (" + protocol::body_kind(request) + ", step " +
                       std::to_string(request.step()) + "): " + e.what();
      return result;
    }
    if (!recorded_reply) continue;  // the trace ends here (cut off): nothing to compare with
    const v1::Envelope expected = protocol::record_envelope(records[j]);
    // A slim trace kept the network as a reference (counts, digest): compare the live one so.
    if (expected.growth_reply().has_network_reference() && reply.has_growth_reply())
      protocol::slim_network(*reply.mutable_growth_reply(), expected.growth_reply().network_reference().file());
    compare_messages(expected, reply, tol, result.differences);
  }
  return result;
}

void print_replay(const ReplayResult& r, const Tolerance& tol, std::ostream& out) {
  out << "replayed " << r.requests << " requests\n";
  if (!r.failure.empty()) out << "FAILED: " << r.failure << "\n";
  out << std::left << std::setw(58) << "field" << std::right << std::setw(10) << "values" << std::setw(14)
      << "max |diff|" << std::setw(14) << "max rel" << std::setw(8) << "beyond\n";
  for (const auto& [path, d] : r.differences) {
    if (path.find(".run_id") != std::string::npos || path == "sequence") continue;
    out << std::left << std::setw(58) << path << std::right << std::setw(10) << d.values << std::setw(14)
        << std::setprecision(3) << std::scientific << d.max_absolute << std::setw(14) << d.max_relative
        << std::setw(7) << d.beyond << "\n";
    if (!d.first_mismatch.empty()) out << "    first: " << d.first_mismatch << "\n";
  }
  // A service that did not answer is not a difference: nothing after that request was compared.
  const char* verdict = !r.failure.empty()                 ? "replay INCOMPLETE: the service did not answer"
                        : within_tolerance(r.differences) ? "replay matches"
                                                          : "replay DIFFERS";
  out << std::defaultfloat << verdict << " (atol " << tol.absolute << ", rtol " << tol.relative << ")\n";
}

}  // namespace angio::trace_tool
