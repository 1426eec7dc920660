// angio-fuzz-messages: mutated requests against a real service process (issue 14).
//
//   angio-fuzz-messages --service build/bin/angio-mechanics --trace RUN/trace.pb --channel mechanics
//                       [--count 100000] [--seed 1] [--silence 10] [--json OUT]
//
// The valid requests of one channel of a recorded trace (Init first, Shutdown left out) are sent
// to a freshly spawned service in their recorded order, with about three mutants of them before
// each valid one. A mutant is either bytes (bits flipped, bytes overwritten,
// inserted or cut, the message truncated, extended or replaced by noise) or a field changed
// through protobuf reflection (a number set to NaN, ±inf, 0, −1 or an extreme, a repeated field
// shortened, lengthened or emptied, a string or enum made invalid, a sub-message cleared, the
// header's run id, step or version changed, the body swapped for another request's).
//
// Every mutant must be answered, within the silence timeout (heartbeats extend it), by an Error
// with a reason, or by the reply kind of its request whose values pass the reply checks (a
// mutant may be a valid request). The service must stay up. An accepted mutant may leave the
// session where the recorded requests no longer fit (another step, another mesh): when a valid
// request is refused, or a mutant was a valid Shutdown, the episode ends and a fresh service is
// started. Failures (a crash, a hang, an unparseable or empty-reason reply, a reply that fails
// its checks) are printed with the mutant kept as a file; exit status 1 when there is any.
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <google/protobuf/reflection.h>
#include <google/protobuf/stubs/logging.h>
#include <nlohmann/json.hpp>
#include <zmq.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "orchestrator/supervision/child_process.hpp"
#include "protocol/envelope.hpp"
#include "protocol/reply_checks.hpp"
#include "protocol/trace.hpp"

namespace fs = std::filesystem;
namespace pb = google::protobuf;
namespace v1 = ::angiocosim::v1;
using angio::orchestrator::ChildProcess;

namespace {

using Rng = std::mt19937_64;

std::size_t pick(Rng& rng, std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng); }
bool coin(Rng& rng, double p = 0.5) { return std::uniform_real_distribution<double>(0, 1)(rng) < p; }

// ---------------------------------------------------------------------------------------------
// Mutations

double extreme_double(Rng& rng, double value) {
  const double choices[] = {std::nan(""), INFINITY, -INFINITY, 0.0, -0.0, -1.0, 1e300, -1e300,
                            5e-324, value * (1 + 1e-9), -value, value * 1e6};
  return choices[pick(rng, std::size(choices))];
}

std::int64_t extreme_int(Rng& rng, std::int64_t value) {
  const std::int64_t choices[] = {0, 1, -1, value + 1, value - 1, std::numeric_limits<std::int32_t>::max(),
                                  std::numeric_limits<std::int32_t>::min(), std::numeric_limits<std::int64_t>::max(),
                                  std::numeric_limits<std::int64_t>::min(), std::int64_t(rng() >> 1)};
  return choices[pick(rng, std::size(choices))];
}

std::string noise(Rng& rng, std::size_t n) {
  std::string s(n, '\0');
  for (auto& c : s) c = char(rng() & 0xff);
  return s;
}

void mutate_string(Rng& rng, std::string& s) {
  switch (pick(rng, 5)) {
    case 0: s.clear(); break;
    case 1: s = noise(rng, pick(rng, 64)); break;
    case 2: s.resize(pick(rng, s.size() + 1)); break;
    case 3: if (!s.empty()) s[pick(rng, s.size())] ^= char(1 << pick(rng, 8)); break;
    default: s += noise(rng, 1 + pick(rng, 4096)); break;
  }
}

// One leaf change of field f of m (repeated fields: an element changed, or the length changed).
void mutate_leaf(Rng& rng, pb::Message& m, const pb::FieldDescriptor* f) {
  const pb::Reflection* r = m.GetReflection();
  using T = pb::FieldDescriptor;
  if (f->is_repeated()) {
    const int n = r->FieldSize(m, f);
    const auto what = pick(rng, 5);
    if (what == 0) { r->ClearField(&m, f); return; }
    if (what == 1 && n > 0) { for (int k = pick(rng, std::size_t(n)) + 1; k > 0; --k) r->RemoveLast(&m, f); return; }
    if (what == 2 && n > 0 && f->cpp_type() != T::CPPTYPE_MESSAGE) {
      for (int k = pick(rng, 16) + 1; k > 0; --k) {  // append copies of the last element
        switch (f->cpp_type()) {
          case T::CPPTYPE_DOUBLE: r->AddDouble(&m, f, r->GetRepeatedDouble(m, f, n - 1)); break;
          case T::CPPTYPE_FLOAT: r->AddFloat(&m, f, r->GetRepeatedFloat(m, f, n - 1)); break;
          case T::CPPTYPE_INT32: r->AddInt32(&m, f, r->GetRepeatedInt32(m, f, n - 1)); break;
          case T::CPPTYPE_INT64: r->AddInt64(&m, f, r->GetRepeatedInt64(m, f, n - 1)); break;
          case T::CPPTYPE_UINT32: r->AddUInt32(&m, f, r->GetRepeatedUInt32(m, f, n - 1)); break;
          case T::CPPTYPE_UINT64: r->AddUInt64(&m, f, r->GetRepeatedUInt64(m, f, n - 1)); break;
          case T::CPPTYPE_BOOL: r->AddBool(&m, f, true); break;
          case T::CPPTYPE_ENUM: r->AddEnumValue(&m, f, 0); break;
          case T::CPPTYPE_STRING: r->AddString(&m, f, r->GetRepeatedString(m, f, n - 1)); break;
          default: break;
        }
      }
      return;
    }
    if (n == 0) return;
    const int i = int(pick(rng, std::size_t(n)));
    switch (f->cpp_type()) {
      case T::CPPTYPE_DOUBLE: r->SetRepeatedDouble(&m, f, i, extreme_double(rng, r->GetRepeatedDouble(m, f, i))); break;
      case T::CPPTYPE_FLOAT: r->SetRepeatedFloat(&m, f, i, float(extreme_double(rng, r->GetRepeatedFloat(m, f, i)))); break;
      case T::CPPTYPE_INT32: r->SetRepeatedInt32(&m, f, i, std::int32_t(extreme_int(rng, r->GetRepeatedInt32(m, f, i)))); break;
      case T::CPPTYPE_INT64: r->SetRepeatedInt64(&m, f, i, extreme_int(rng, r->GetRepeatedInt64(m, f, i))); break;
      case T::CPPTYPE_UINT32: r->SetRepeatedUInt32(&m, f, i, std::uint32_t(extreme_int(rng, r->GetRepeatedUInt32(m, f, i)))); break;
      case T::CPPTYPE_UINT64: r->SetRepeatedUInt64(&m, f, i, std::uint64_t(extreme_int(rng, std::int64_t(r->GetRepeatedUInt64(m, f, i))))); break;
      case T::CPPTYPE_BOOL: r->SetRepeatedBool(&m, f, i, !r->GetRepeatedBool(m, f, i)); break;
      case T::CPPTYPE_ENUM: r->SetRepeatedEnumValue(&m, f, i, int(pick(rng, 40)) - 2); break;
      case T::CPPTYPE_STRING: { std::string s = r->GetRepeatedString(m, f, i); mutate_string(rng, s); r->SetRepeatedString(&m, f, i, s); break; }
      case T::CPPTYPE_MESSAGE: r->MutableRepeatedMessage(&m, f, i)->Clear(); break;
    }
    return;
  }
  switch (f->cpp_type()) {
    case T::CPPTYPE_DOUBLE: r->SetDouble(&m, f, extreme_double(rng, r->GetDouble(m, f))); break;
    case T::CPPTYPE_FLOAT: r->SetFloat(&m, f, float(extreme_double(rng, r->GetFloat(m, f)))); break;
    case T::CPPTYPE_INT32: r->SetInt32(&m, f, std::int32_t(extreme_int(rng, r->GetInt32(m, f)))); break;
    case T::CPPTYPE_INT64: r->SetInt64(&m, f, extreme_int(rng, r->GetInt64(m, f))); break;
    case T::CPPTYPE_UINT32: r->SetUInt32(&m, f, std::uint32_t(extreme_int(rng, r->GetUInt32(m, f)))); break;
    case T::CPPTYPE_UINT64: r->SetUInt64(&m, f, std::uint64_t(extreme_int(rng, std::int64_t(r->GetUInt64(m, f))))); break;
    case T::CPPTYPE_BOOL: r->SetBool(&m, f, !r->GetBool(m, f)); break;
    case T::CPPTYPE_ENUM: r->SetEnumValue(&m, f, int(pick(rng, 40)) - 2); break;
    case T::CPPTYPE_STRING: { std::string s = r->GetString(m, f); mutate_string(rng, s); r->SetString(&m, f, s); break; }
    case T::CPPTYPE_MESSAGE: r->ClearField(&m, f); break;
  }
}

// Walks down set sub-messages at random and changes one field there.
void mutate_field(Rng& rng, pb::Message& m, int depth = 0) {
  const pb::Descriptor* d = m.GetDescriptor();
  if (d->field_count() == 0) return;
  const pb::FieldDescriptor* f = d->field(int(pick(rng, std::size_t(d->field_count()))));
  const pb::Reflection* r = m.GetReflection();
  if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE && depth < 8 && coin(rng, 0.7)) {
    if (f->is_repeated()) {
      const int n = r->FieldSize(m, f);
      if (n > 0) return mutate_field(rng, *r->MutableRepeatedMessage(&m, f, int(pick(rng, std::size_t(n)))), depth + 1);
    } else if (r->HasField(m, f) || coin(rng, 0.2)) {
      return mutate_field(rng, *r->MutableMessage(&m, f), depth + 1);
    }
  }
  mutate_leaf(rng, m, f);
}

std::string mutate_bytes(Rng& rng, std::string b) {
  switch (pick(rng, 7)) {
    case 0: for (int k = int(pick(rng, 8)) + 1; k > 0 && !b.empty(); --k) b[pick(rng, b.size())] ^= char(1 << pick(rng, 8)); break;
    case 1: for (int k = int(pick(rng, 8)) + 1; k > 0 && !b.empty(); --k) b[pick(rng, b.size())] = char(rng() & 0xff); break;
    case 2: b.resize(pick(rng, b.size() + 1)); break;
    case 3: b.insert(pick(rng, b.size() + 1), noise(rng, 1 + pick(rng, 32))); break;
    case 4: if (!b.empty()) { const auto at = pick(rng, b.size()); b.erase(at, 1 + pick(rng, b.size() - at)); } break;
    case 5: b += noise(rng, 1 + pick(rng, 256)); break;
    default: b = noise(rng, pick(rng, 512)); break;
  }
  return b;
}

// ---------------------------------------------------------------------------------------------
// One service process and its session

struct Answer {
  bool answered = false;
  bool parsed = false;
  v1::Envelope envelope;
  double seconds = 0;
};

class Service {
 public:
  Service(const std::vector<std::string>& command, const std::string& dir, double silence) : silence_(silence) {
    const std::string endpoint = "ipc://" + dir + "/fuzz.sock";
    fs::remove(dir + "/fuzz.sock");
    std::vector<std::string> argv = command;
    for (const char* a : {"--bind", endpoint.c_str(), "--heartbeat", "0.2"}) argv.emplace_back(a);
    child_ = std::make_unique<ChildProcess>(argv, dir + "/service.log");
    socket_ = zmq::socket_t(context_, zmq::socket_type::dealer);
    socket_.set(zmq::sockopt::linger, 0);
    socket_.connect(endpoint);
  }
  ~Service() {
    socket_.close();
    if (child_) child_->terminate(1.0);
  }
  Answer send(const std::string& bytes) {
    Answer a;
    const auto t0 = std::chrono::steady_clock::now();
    (void)socket_.send(zmq::buffer(bytes), zmq::send_flags::none);
    auto last = t0;
    while (true) {
      zmq::pollitem_t item{static_cast<void*>(socket_), 0, ZMQ_POLLIN, 0};
      zmq::poll(&item, 1, std::chrono::milliseconds(100));
      const auto now = std::chrono::steady_clock::now();
      if (item.revents & ZMQ_POLLIN) {
        zmq::message_t msg;
        (void)socket_.recv(msg);
        last = now;
        try {
          v1::Envelope e = angio::protocol::parse_envelope(std::string_view(msg.data<char>(), msg.size()));
          if (e.has_heartbeat()) continue;
          a.envelope = std::move(e);
          a.parsed = true;
        } catch (const std::exception&) {
        }
        a.answered = true;
        break;
      }
      if (!child_->running() || std::chrono::duration<double>(now - last).count() > silence_) break;
    }
    a.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return a;
  }
  bool running() { return child_->running(); }
  std::string exit_description() {
    const auto st = child_->poll();
    if (!st) return "running";
    return st->describe();
  }
  std::string log_tail() const { return child_->log_tail(8); }

 private:
  double silence_;
  zmq::context_t context_;
  zmq::socket_t socket_;
  std::unique_ptr<ChildProcess> child_;
};

// The sizes and tolerance the reply checks need, from the Init the session accepted.
struct SessionShape {
  std::size_t nodes = 0, elements = 0;
  double residual_tolerance = 0;
  static SessionShape of(const v1::Envelope& init) {
    SessionShape s;
    const auto& mesh = init.init().mesh();
    s.nodes = std::size_t(mesh.node_coordinates_size() / 3);
    s.elements = std::size_t(mesh.hex_connectivity_size() / 8);
    if (init.init().mechanics().backend() != "small_strain")  // one linearised step, no tolerance
      s.residual_tolerance = init.init().mechanics().solver().residual_tolerance();
    return s;
  }
};

// Empty when the answer to `request` is acceptable; the failure otherwise.
std::string judge(const v1::Envelope* request, const Answer& a, const SessionShape& shape) {
  if (!a.answered) return "no answer (a hang, or the service died)";
  if (!a.parsed) return "the reply is not a valid envelope";
  const v1::Envelope& e = a.envelope;
  if (e.has_error()) return e.error().reason().empty() ? "an Error without a reason" : "";
  if (!request) return "a reply other than Error to bytes that are not a request: " + angio::protocol::body_kind(e);
  if (e.body_case() != angio::protocol::expected_reply(request->body_case()))
    return "reply " + angio::protocol::body_kind(e) + " to " + angio::protocol::body_kind(*request);
  std::string problem;
  if (e.has_growth_reply()) problem = angio::protocol::growth_reply_problem(e.growth_reply(), shape.nodes, shape.elements);
  if (e.has_mechanics_reply())
    problem = angio::protocol::mechanics_reply_problem(e.mechanics_reply(), shape.nodes, shape.elements,
                                                       shape.residual_tolerance);
  return problem.empty() ? "" : "accepted reply fails its checks: " + problem;
}

struct Counts {
  std::uint64_t mutants = 0, valid = 0, refused = 0, accepted = 0, episodes = 0, failures = 0;
  std::map<std::string, std::uint64_t> codes;  // Error code name → count, for the mutants
  std::map<std::string, std::uint64_t> ends;   // why an episode ended early: the valid request's Error
  double slowest = 0;
};

struct Options {
  std::string service, trace, channel, json, keep = fs::temp_directory_path() / "angio-fuzz-messages";
  std::vector<std::string> service_args;
  std::uint64_t count = 100000, seed = 1;
  double silence = 10;
};

// The valid requests of one channel of a recorded trace (Init first, Shutdown left out).
std::vector<v1::Envelope> read_corpus(const Options& o) {
  std::vector<v1::Envelope> corpus;
  for (const auto& rec : angio::protocol::read_trace(o.trace).records)
    if (rec.channel() == o.channel && rec.direction() == v1::REQUEST) {
      v1::Envelope e = angio::protocol::record_envelope(rec);
      if (!e.has_shutdown()) corpus.push_back(std::move(e));
    }
  if (corpus.empty() || !corpus.front().has_init())
    throw std::runtime_error(o.trace + " has no " + o.channel + " session starting with Init");
  return corpus;
}

// The loop: a fresh service per episode, the recording in order, mutants in between.
class Fuzzer {
 public:
  Fuzzer(Options o, std::vector<v1::Envelope> corpus) : o_(std::move(o)), corpus_(std::move(corpus)), rng_(o_.seed) {}

  // Returns the exit status: 0 no failure, 1 failures, 2 the service does not take the recording.
  int run() {
    fs::create_directories(o_.keep);
    new_episode();
    while (n_.mutants < o_.count) {
      if (cursor_ >= corpus_.size()) new_episode();
      const bool ok = cursor_ > 0 && coin(rng_, 0.75) ? send_mutant() : send_next_valid();  // ~3 mutants per valid one
      if (!ok) return 2;
    }
    svc_.reset();
    return n_.failures == 0 ? 0 : 1;
  }
  void report(double wall) const;

 private:
  void new_episode() {
    svc_.reset();
    std::vector<std::string> command{o_.service};
    command.insert(command.end(), o_.service_args.begin(), o_.service_args.end());
    svc_ = std::make_unique<Service>(command, o_.keep, o_.silence);
    cursor_ = 0;
    shape_ = SessionShape::of(corpus_.front());
    ++n_.episodes;
  }

  void fail(const std::string& why, const std::string& bytes) {
    ++n_.failures;
    const std::string file = o_.keep + "/failure" + std::to_string(n_.failures) + ".bin";
    std::ofstream(file, std::ios::binary) << bytes;
    std::cerr << "FAILURE after " << n_.mutants << " mutants: " << why << " (mutant: " << file << ")\n"
              << svc_->log_tail() << "\n";
  }

  // A mutant of a recorded request (mostly the next one): one to three fields, a header field,
  // another request's body, or its bytes.
  std::string make_mutant() {
    const v1::Envelope& base = coin(rng_, 0.7) ? corpus_[cursor_] : corpus_[pick(rng_, corpus_.size())];
    if (!coin(rng_, 0.6)) return mutate_bytes(rng_, base.SerializeAsString());
    v1::Envelope mutant = base;
    const auto how = pick(rng_, 20);  // header changes rarely: an accepted one ends the episode
    if (how == 0) *mutant.mutable_run_id() = noise(rng_, pick(rng_, 20));
    else if (how == 1) mutant.set_step(std::uint32_t(extreme_int(rng_, mutant.step())));
    else if (how == 2) mutant.set_protocol_version(std::uint32_t(pick(rng_, 4)));
    else if (how == 3) {  // another request's body under this header
      const v1::Envelope& other = corpus_[pick(rng_, corpus_.size())];
      const auto* f = other.GetDescriptor()->FindFieldByNumber(int(other.body_case()));
      if (f) mutant.GetReflection()->MutableMessage(&mutant, f)->CopyFrom(other.GetReflection()->GetMessage(other, f));
    } else {
      for (int k = int(pick(rng_, 3)) + 1; k > 0; --k) mutate_field(rng_, mutant);
    }
    return mutant.SerializeAsString();
  }

  bool send_mutant() {
    const std::string bytes = make_mutant();
    v1::Envelope seen;  // the mutant as the service will parse it (bytes may still be a request)
    const bool is_request = seen.ParseFromString(bytes) && angio::protocol::is_request(seen);
    if (is_request && seen.has_shutdown()) return true;  // a valid Shutdown would end the session
    if (++n_.mutants % 10000 == 0)  // a long run shows where it is, and what it found so far
      std::fprintf(stderr, "angio-fuzz-messages %s: %llu mutants, %llu failures\n", o_.channel.c_str(),
                   (unsigned long long)n_.mutants, (unsigned long long)n_.failures);
    const Answer a = svc_->send(bytes);
    n_.slowest = std::max(n_.slowest, a.seconds);
    const std::string why = judge(is_request ? &seen : nullptr, a, shape_);
    if (!why.empty() || !svc_->running()) {
      fail(why.empty() ? "the service " + svc_->exit_description() : why, bytes);
      new_episode();
    } else if (a.envelope.has_error()) {
      ++n_.refused;
      ++n_.codes[v1::ErrorCode_Name(a.envelope.error().code())];
    } else {
      accepted(seen);
    }
    return true;
  }

  // An accepted mutant took the place of the recorded requests up to its (step, iteration):
  // skip those, which the service would now refuse as repeated.
  void accepted(const v1::Envelope& seen) {
    ++n_.accepted;
    if (seen.has_init()) shape_ = SessionShape::of(seen);
    auto key = [](const v1::Envelope& e) { return std::pair{e.step(), e.iteration()}; };
    while (cursor_ < corpus_.size() && key(corpus_[cursor_]) <= key(seen)) ++cursor_;
  }

  // False when the service does not even take the recorded Init (nothing to fuzz against).
  bool send_next_valid() {
    const v1::Envelope& request = corpus_[cursor_++];
    const std::string bytes = request.SerializeAsString();
    const Answer a = svc_->send(bytes);
    ++n_.valid;
    if (!svc_->running() || !a.answered) {
      const std::string how = svc_->running() ? "no answer within " + std::to_string(int(o_.silence)) + " s (a hang)"
                                              : "the service " + svc_->exit_description();
      fail("valid request " + angio::protocol::body_kind(request) + ": " + how, bytes);
      if (cursor_ == 1) return false;
      new_episode();
      return true;
    }
    if (a.parsed && a.envelope.has_error()) {  // an accepted mutant moved the session on
      ++n_.ends[v1::ErrorCode_Name(a.envelope.error().code()) + ": " + a.envelope.error().reason().substr(0, 60)];
      cursor_ = corpus_.size();
      return true;
    }
    const std::string why = judge(&request, a, shape_);
    if (!why.empty()) {
      fail("valid request " + angio::protocol::body_kind(request) + ": " + why, bytes);
      new_episode();
    }
    return true;
  }

  Options o_;
  std::vector<v1::Envelope> corpus_;
  Rng rng_;
  Counts n_;
  std::unique_ptr<Service> svc_;
  std::size_t cursor_ = 0;
  SessionShape shape_;
};

void Fuzzer::report(double wall) const {
  std::printf("angio-fuzz-messages %s: %llu mutants (seed %llu): %llu refused with a reason, %llu accepted as "
              "valid requests, %llu failures; %llu valid requests, %llu service processes; slowest answer %.2f s, "
              "%.1f s in all\n",
              o_.channel.c_str(), (unsigned long long)n_.mutants, (unsigned long long)o_.seed,
              (unsigned long long)n_.refused, (unsigned long long)n_.accepted, (unsigned long long)n_.failures,
              (unsigned long long)n_.valid, (unsigned long long)n_.episodes, n_.slowest, wall);
  for (const auto& [code, k] : n_.codes) std::printf("  %-20s %llu\n", code.c_str(), (unsigned long long)k);
  std::printf("episodes ended by a refused valid request (an accepted mutant had moved the session on):\n");
  for (const auto& [why, k] : n_.ends) std::printf("  %6llu  %s\n", (unsigned long long)k, why.c_str());
  if (o_.json.empty()) return;
  nlohmann::json j{{"channel", o_.channel}, {"mutants", n_.mutants}, {"seed", o_.seed}, {"refused", n_.refused},
                   {"accepted", n_.accepted}, {"failures", n_.failures}, {"valid_requests", n_.valid},
                   {"service_processes", n_.episodes}, {"slowest_s", n_.slowest}, {"wall_s", wall},
                   {"error_codes", n_.codes}};
  std::ofstream(o_.json) << j.dump(1) << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"angio-fuzz-messages: mutated requests against a real service process"};
  Options o;
  app.add_option("--service", o.service, "the service executable")->required();
  app.add_option("--service-arg", o.service_args, "one more argument for the service (repeatable)")->allow_extra_args(false);
  app.add_option("--trace", o.trace, "a recorded trace whose requests are the valid corpus")->required();
  app.add_option("--channel", o.channel, "growth or mechanics")->required();
  app.add_option("--count", o.count, "mutants to send");
  app.add_option("--seed", o.seed, "random seed (the sequence of mutants is deterministic)");
  app.add_option("--silence", o.silence, "seconds without any message (reply or heartbeat) that count as a hang");
  app.add_option("--keep", o.keep, "folder for failing mutants and the service logs");
  app.add_option("--json", o.json, "write the counts here");
  CLI11_PARSE(app, argc, argv);
  pb::SetLogHandler(nullptr);  // mutants carry invalid UTF-8 in string fields by design
  try {
    Fuzzer fuzzer(o, read_corpus(o));
    const auto t0 = std::chrono::steady_clock::now();
    const int status = fuzzer.run();
    if (status == 2) std::cerr << "angio-fuzz-messages: the service does not take the recorded Init; stopping\n";
    fuzzer.report(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    return status;
  } catch (const std::exception& e) {
    std::cerr << "angio-fuzz-messages: " << e.what() << "\n";
    return 2;
  }
}
