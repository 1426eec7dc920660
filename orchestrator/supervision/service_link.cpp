#include "orchestrator/supervision/service_link.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "orchestrator/supervision/interrupt.hpp"
#include "protocol/transport.hpp"

namespace angio::orchestrator {

namespace fs = std::filesystem;

namespace {
std::string seconds_text(double s) {
  std::ostringstream out;
  out.precision(3);
  out << s;
  return out.str();
}
// A file only this user can read, created afresh (never through an existing file or link).
void write_private_file(const std::string& path, const std::string& text) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd < 0) throw std::runtime_error("cannot create " + path + ": " + std::strerror(errno));
  const bool written = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  if (::close(fd) != 0 || !written) throw std::runtime_error("cannot write " + path);
}

}  // namespace

ServiceLink::ServiceLink(std::string name, LaunchConfig launch, std::string log_dir,
                         std::string socket_dir, std::uint64_t message_cap)
    : name_(std::move(name)),
      launch_(std::move(launch)),
      log_dir_(std::move(log_dir)),
      socket_dir_(std::move(socket_dir)),
      message_cap_(message_cap) {}

ServiceLink::~ServiceLink() {
  // The client's socket must close before the context it lives in; the child must not outlive us.
  client_.reset();
  if (child_) child_->terminate(1.0);
}

std::string ServiceLink::describe() const {
  if (child_) return name_ + " service (pid " + std::to_string(child_->pid()) + ")";
  if (!endpoint_.empty()) return name_ + " service at " + endpoint_;
  return name_ + " service";
}

// The services run in lockstep, so while one computes the other's OpenMP threads would spin in
// libgomp's default wait policy on the cores the computing one needs (perf: 4 % of a LAC run's
// samples; passive: 4 CPU-s less and ≈ 1 s less wall, docs/performance.md). A user's own
// OMP_WAIT_POLICY is kept.
const std::vector<std::string> kServiceEnvironment = {"OMP_WAIT_POLICY=passive"};

void ServiceLink::spawn() {
  if (launch_.connect()) {
    endpoint_ = launch_.endpoint;
    return;
  }
  const std::string bind =
      launch_.bind.empty() ? "ipc://" + socket_dir_ + "/" + name_ + ".sock" : launch_.bind;
  endpoint_file_ = socket_dir_ + "/" + name_ + ".endpoint";
  std::vector<std::string> argv = launch_.command;
  argv.insert(argv.end(), {"--bind", bind, "--endpoint-file", endpoint_file_, "--heartbeat",
                           seconds_text(launch_.heartbeat_interval), "--max-message-bytes",
                           std::to_string(message_cap_)});
  try {
    if (!launch_.bind.empty()) secure_with_run_keys(argv);
    child_ = std::make_unique<ChildProcess>(argv, log_dir_ + "/" + name_ + ".log", kServiceEnvironment);
  } catch (const std::exception& e) {
    throw ServiceFailure(name_, FailureKind::kNotStarted,
                         std::string("could not be started: ") + e.what());
  }
}

// A service bound anywhere but the private folder (a loopback tcp port, an ipc path of the
// user's) is reachable by other local users, so the link is CURVE with keys made for this run:
// the service admits only this run's client key and the client checks the service's key. The
// service's secret reaches it in a 0600 file inside the run's 0700 socket folder, named on its
// command line (the path is public, the key is not), and is deleted once the service has bound
// (connect()). A file rather than an environment variable: the service reads it the way a
// hand-started service reads its own key file, and it leaves no copy in /proc/PID/environ or in
// the environment of anything the service may start.
void ServiceLink::secure_with_run_keys(std::vector<std::string>& argv) {
  const auto server = protocol::generate_curve_key_pair();
  const auto client = protocol::generate_curve_key_pair();
  key_files_ = {socket_dir_ + "/" + name_ + ".curve-secret", socket_dir_ + "/" + name_ + ".curve-clients"};
  write_private_file(key_files_[0], server.secret_key + "\n");
  write_private_file(key_files_[1], client.public_key + "\n");
  argv.insert(argv.end(), {"--curve-secret-file", key_files_[0], "--curve-authorized-keys", key_files_[1]});
  launch_.curve.server_public = server.public_key;
  launch_.curve.client_public = client.public_key;
  launch_.curve.client_secret = client.secret_key;
}

void ServiceLink::remove_key_files() {
  std::error_code ignored;
  for (const auto& f : key_files_) fs::remove(f, ignored);
  key_files_.clear();
}

std::string ServiceLink::wait_for_endpoint_file(const std::string& path) {
  const auto start = std::chrono::steady_clock::now();
  for (;;) {
    check_alive();
    std::ifstream in(path);
    std::string text;
    if (in && std::getline(in, text)) {
      while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
      try {
        protocol::check_endpoint(text);
        return text;
      } catch (const std::invalid_argument&) {
        // Half-written: read again.
      }
    }
    const double waited =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (waited > launch_.start_timeout)
      throw ServiceFailure(name_, FailureKind::kNotStarted,
                           "did not publish its endpoint within " +
                               seconds_text(launch_.start_timeout) + " s (log: " +
                               child_->log_path() + ")");
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

void ServiceLink::connect(zmq::context_t& context, const std::string& run_id) {
  if (child_) endpoint_ = wait_for_endpoint_file(endpoint_file_);
  remove_key_files();  // read at the service's start, before it bound and published its endpoint
  protocol::ClientOptions options;
  options.endpoint = endpoint_;
  options.channel = name_;
  options.silence_timeout_seconds = launch_.silence_timeout;
  options.call_timeout_seconds = launch_.call_timeout;
  options.curve = launch_.curve;
  options.max_message_bytes = message_cap_;
  if (options.curve.enabled() && options.curve.client_secret.empty()) {
    const auto own = protocol::generate_curve_key_pair();  // a fresh client identity for this run
    options.curve.client_public = own.public_key;
    options.curve.client_secret = own.secret_key;
  }
  client_ = std::make_unique<protocol::ServiceClient>(context, options, run_id);
}

void ServiceLink::check_alive() {
  if (interrupt_due())
    throw Interrupted(std::string("interrupted by signal ") + std::to_string(interrupt_signal()));
  if (!child_) return;
  if (auto status = child_->poll()) {
    std::string cause = status->describe();
    const std::string tail = child_->log_tail(3);
    if (!tail.empty()) cause += "; last log lines:\n" + tail;
    throw ServiceFailure(name_, FailureKind::kDied, cause);
  }
}

void ServiceLink::stop(const std::string& reason, bool service_is_healthy) {
  if (stopped_) return;
  stopped_ = true;
  const bool alive = !child_ || child_->running();
  if (client_ && alive && service_is_healthy) client_->shutdown(reason, 2.0);
  if (child_) {
    // A clean Shutdown makes the child exit by itself; give it a moment before signals.
    if (service_is_healthy) child_->wait_for(2.0);
    child_->terminate(2.0);
  }
}

}  // namespace angio::orchestrator
