// angio-trace: read, compare and replay angiocosim message traces.
//   angio-trace summary TRACE
//   angio-trace show TRACE [--step N] [--kind K] [--channel C] [--max-values M]
//   angio-trace json TRACE [--no-bulk]
//   angio-trace diff A B [--atol X] [--rtol Y]
//   angio-trace replay TRACE --endpoint E [--channel mechanics] [--set PATH=VALUE ...] [--json] [--atol X] [--rtol Y]
//   angio-trace frames TRACE --out DIR [--run-dir RUN]
// Exit status (docs/protocol.md#angio-trace): 0 success / no difference; 1 a difference (diff,
// replay) or no matching message (show); 2 bad usage or an input that is not a readable trace;
// 3 replay: the service could not be reached or a call failed; 4 a trace is cut off or damaged
// (what could be read before the damage was still printed, the problem names its byte offset).
#include <filesystem>
#include <iostream>
#include <optional>

#include <CLI/CLI.hpp>
#include <google/protobuf/text_format.h>

#include "orchestrator/trace_tool/frames_from_trace.hpp"
#include "orchestrator/trace_tool/replay.hpp"
#include "orchestrator/trace_tool/trace_inspect.hpp"
#include "protocol/version.hpp"

namespace {

using namespace angio;
namespace v1 = ::angiocosim::v1;

// Keeps the first `keep` values of every repeated scalar field, so `show` stays readable.
void shorten(google::protobuf::Message& m, int keep) {
  const auto* d = m.GetDescriptor();
  const auto* r = m.GetReflection();
  for (int k = 0; k < d->field_count(); ++k) {
    const auto* f = d->field(k);
    if (f->cpp_type() == google::protobuf::FieldDescriptor::CPPTYPE_MESSAGE) {
      if (f->is_repeated())
        for (int i = 0; i < r->FieldSize(m, f); ++i) shorten(*r->MutableRepeatedMessage(&m, f, i), keep);
      else if (r->HasField(m, f))
        shorten(*r->MutableMessage(&m, f), keep);
      continue;
    }
    if (!f->is_repeated()) continue;
    while (r->FieldSize(m, f) > keep) r->RemoveLast(&m, f);
  }
}

int show(const protocol::Trace& t, long step, const std::string& kind, const std::string& channel, int max_values) {
  int shown = 0;
  for (std::size_t i = 0; i < t.records.size(); ++i) {
    const auto& rec = t.records[i];
    v1::Envelope e = protocol::record_envelope(rec, true);
    if (step >= 0 && e.step() != std::uint32_t(step)) continue;
    if (!kind.empty() && protocol::body_kind(e) != kind) continue;
    if (!channel.empty() && rec.channel() != channel) continue;
    if (max_values >= 0) shorten(e, max_values);
    std::string text;
    google::protobuf::TextFormat::PrintToString(e, &text);
    std::cout << "# record " << i + 1 << ": " << rec.channel() << " " << (rec.direction() == v1::REQUEST ? "request" : "reply")
              << ", " << rec.wire_bytes() << " bytes" << (max_values >= 0 ? " (repeated fields cut to " + std::to_string(max_values) + " values)" : "")
              << "\n" << text << "\n";
    ++shown;
  }
  if (!shown) {
    std::cerr << "angio-trace show: no message matches\n";
    return 1;
  }
  return 0;
}

constexpr int kExitOk = 0, kExitDiffers = 1, kExitUsage = 2, kExitUnreachable = 3, kExitDamaged = 4;

void warn_incomplete(const protocol::Trace& t, const std::string& path) {
  if (!t.complete) std::cerr << "angio-trace: " << path << ": " << t.problem << "\n";
}

// A result that would be a success is not one when an input was cut off or damaged.
int unless_incomplete(int code, std::initializer_list<const protocol::Trace*> traces) {
  if (code != kExitOk) return code;
  for (const protocol::Trace* t : traces)
    if (!t->complete) return kExitDamaged;
  return kExitOk;
}

// 3 when the service did not answer every request (unreachable, timed out, died), 1 when it
// answered differently, 4 when it matched a trace that is cut off or damaged.
struct ReplayOptions {
  std::string endpoint, channel = "mechanics";
  double silence = 30;
  std::vector<std::string> settings;  // --set: the Init's config changed
  bool json = false;
  std::string record;                 // --record: the live replies as a trace
  std::vector<int> remesh;            // --remesh NX,NY,NZ: the same box on another mesh
};

int replay_against(const protocol::Trace& t, const ReplayOptions& r, const trace_tool::Tolerance& tol) {
  const std::string& endpoint = r.endpoint;
  const std::string& channel = r.channel;
  const double silence = r.silence;
  zmq::context_t ctx;
  protocol::ClientOptions o;
  o.endpoint = endpoint;
  o.channel = channel;
  o.silence_timeout_seconds = silence;
  protocol::ServiceClient client(ctx, o, t.header.run_id());
  std::unique_ptr<protocol::TraceWriter> record;
  if (!r.record.empty()) record = std::make_unique<protocol::TraceWriter>(r.record, t.header);
  std::optional<trace_tool::Remesher> remesh;
  if (!r.remesh.empty()) remesh.emplace(std::array<int, 3>{r.remesh[0], r.remesh[1], r.remesh[2]});
  const auto result = trace_tool::replay(t, channel, client, tol, r.settings, record.get(), remesh ? &*remesh : nullptr);
  if (record) record->finish(result.failure.empty() ? "replay finished" : "replay failed: " + result.failure);
  if (result.failure.empty()) client.shutdown("replay finished");
  if (r.json) std::cout << trace_tool::replay_json(result) << "\n";
  else trace_tool::print_replay(result, tol, std::cout);
  if (!result.failure.empty()) return kExitUnreachable;
  return unless_incomplete(trace_tool::within_tolerance(result.differences) ? kExitOk : kExitDiffers, {&t});
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"angio-trace: inspect, compare and replay angiocosim traces"};
  app.require_subcommand(1);
  std::string path, path_b, kind, channel;
  long step = -1;
  int max_values = 12;
  bool no_bulk = false;
  trace_tool::Tolerance tol;

  auto* summary = app.add_subcommand("summary", "steps, message sizes, per-step compute / wait / transfer per service");
  summary->add_option("trace", path)->required()->check(CLI::ExistingFile);
  auto* show_cmd = app.add_subcommand("show", "print messages as text");
  show_cmd->add_option("trace", path)->required()->check(CLI::ExistingFile);
  show_cmd->add_option("--step", step, "only this step");
  show_cmd->add_option("--kind", kind, "only this body kind (init, growth_step, mechanics_reply, ...)");
  show_cmd->add_option("--channel", channel, "only this channel (growth, mechanics)");
  show_cmd->add_option("--max-values", max_values, "values shown per repeated field (-1 = all)");
  auto* json = app.add_subcommand("json", "the whole trace as JSON");
  json->add_option("trace", path)->required()->check(CLI::ExistingFile);
  json->add_flag("--no-bulk", no_bulk, "leave out the message bodies");
  auto* diff = app.add_subcommand("diff", "first payload difference between two traces");
  diff->add_option("a", path)->required()->check(CLI::ExistingFile);
  diff->add_option("b", path_b)->required()->check(CLI::ExistingFile);
  auto* frames = app.add_subcommand("frames", "rebuild the output frames from a trace (and its run's frames)");
  frames->add_option("trace", path)->required()->check(CLI::ExistingFile);
  std::string run_dir, out_dir;
  frames->add_option("--run-dir", run_dir, "where a slim trace's frame files are (default: the trace's folder)");
  frames->add_option("--out", out_dir, "folder to write the rebuilt frames to")->required();
  auto* rep = app.add_subcommand("replay", "send recorded requests to a service and compare its replies");
  rep->add_option("trace", path)->required()->check(CLI::ExistingFile);
  ReplayOptions ro;
  rep->add_option("--endpoint", ro.endpoint, "the service to replay against (it must be running)")->required();
  rep->add_option("--channel", ro.channel, "which recorded channel to replay")->capture_default_str();
  rep->add_option("--silence-timeout", ro.silence, "seconds without any message before giving up")->capture_default_str();
  rep->add_option("--set", ro.settings,
                  "PATH=VALUE: replay under another setting of the service's config (e.g. fibres.quadrature_points=80, "
                  "backend_properties.threads=1); the differences are then that setting's error, path by path");
  rep->add_flag("--json", ro.json, "print the comparison as one JSON object");
  rep->add_option("--remesh", ro.remesh,
                  "NX,NY,NZ: replay the mechanics on the same box with these divisions, each solve's phi and rho "
                  "carried over (exact for a nested refinement); replies are recorded (--record), not compared")
      ->delimiter(',')
      ->expected(3);
  rep->add_option("--record", ro.record, "write the requests sent and the live replies as a trace (a reference to replay other settings against)");
  for (auto* c : {diff, rep}) {
    c->add_option("--atol", tol.absolute, "absolute tolerance for numbers")->capture_default_str();
    c->add_option("--rtol", tol.relative, "relative tolerance for numbers")->capture_default_str();
  }
  app.set_version_flag("--version", [] { return protocol::version_line("angio-trace"); });
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11's own codes (105, 106, ...) are not ours: --help is 0, every other problem is usage.
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  }

  try {
    const protocol::Trace t = protocol::read_trace(path);
    warn_incomplete(t, path);
    if (*summary) {
      trace_tool::print_summary(t, std::cout);
      return unless_incomplete(kExitOk, {&t});
    }
    if (*show_cmd) return unless_incomplete(show(t, step, kind, channel, max_values), {&t});
    if (*json) {
      std::cout << trace_tool::trace_json(t, !no_bulk) << "\n";
      return unless_incomplete(kExitOk, {&t});
    }
    if (*diff) {
      const protocol::Trace b = protocol::read_trace(path_b);
      warn_incomplete(b, path_b);
      const auto d = trace_tool::diff_traces(t, b, tol);
      if (!d.first_record) {
        std::cout << (d.identical_bytes ? "identical payloads" : "payloads agree within tolerance") << " ("
                  << t.records.size() << " records)\n";
        return unless_incomplete(kExitOk, {&t, &b});
      }
      std::cout << d.description << "\n";
      return kExitDiffers;
    }
    if (*frames) {
      if (run_dir.empty()) run_dir = std::filesystem::path(path).parent_path().string();
      if (run_dir.empty()) run_dir = ".";
      const std::size_t n = trace_tool::rebuild_frames(t, run_dir, out_dir);
      std::cout << "rebuilt " << n << " frames in " << out_dir << "\n";
      return unless_incomplete(kExitOk, {&t});
    }
    if (*rep) return replay_against(t, ro, tol);
  } catch (const std::exception& e) {
    std::cerr << "angio-trace: " << e.what() << "\n";
    return kExitUsage;
  }
  return kExitUsage;
}
