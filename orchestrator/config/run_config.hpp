#pragma once
// The typed run configuration of angio-run (docs/orchestrator.md#config).
//
// load_config() reads a YAML file, applies `--set key.path=value` overrides to the tree, and
// validates everything before anything is started: unknown keys, wrong types, out-of-range values
// and missing executables are all collected and thrown together as one ConfigError whose problems
// read `file:line:column: key: reason` (or `--set:key: reason` for an override). The physics
// sections are the protocol's own typed messages, overlaid on protocol::default_*_config(), so the
// YAML keys are the model's words (growth.branch_rate, mechanics.active_stress.decay, ...).
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "geometry/hex_mesh.hpp"
#include "geometry/probes.hpp"
#include "orchestrator/fidelity/fidelity_choice.hpp"
#include "protocol/envelope.hpp"
#include "protocol/transport.hpp"

namespace angio::orchestrator {

namespace v1 = ::angiocosim::v1;

class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(std::vector<std::string> problems);
  const std::vector<std::string>& problems() const { return problems_; }

 private:
  std::vector<std::string> problems_;
};

// How to reach one service: spawn `command` (the orchestrator appends --bind/--endpoint-file/
// --heartbeat), or connect to `endpoint` that someone else started.
struct LaunchConfig {
  std::vector<std::string> command;  // resolved: command[0] is an absolute path when spawning
  std::string endpoint;              // connect mode when set (command then empty)
  std::string bind;                  // spawn mode: endpoint for --bind; empty = private ipc://
  double silence_timeout = 5.0;      // s without any message (heartbeat or reply) = hung
  double call_timeout = 3600.0;      // s, hard bound on one request
  double start_timeout = 20.0;       // s for a spawned service to publish its endpoint
  double heartbeat_interval = 0.5;   // s, passed to spawned services
  // Connect mode only: CurveZMQ for the link (docs/orchestrator.md, "Remote services"). The key
  // files as resolved (absolute) and the keys read from them at load time. No client key file =
  // a fresh client key pair per run (for servers that admit any client holding their key).
  std::string curve_server_public_key_file, curve_client_secret_key_file;
  protocol::CurveKeys curve;
  bool connect() const { return !endpoint.empty(); }
};

struct RunSection {
  std::string output_dir;            // the run directory (must not exist yet)
  std::uint64_t seed = 1;
  double end_time = 6.0;             // days
  std::string time_steps = "published";  // "published" (model.md §3) or "fixed"
  double dt = 0.125;                 // days, fixed steps only
  std::uint32_t output_interval = 1;      // write a ParaView frame every this many steps
  std::uint32_t checkpoint_interval = 0;  // checkpoint every this many steps; 0 = never
  // trace.pb: "slim" keeps a frame's network as a reference to its .vtp (every other message
  // whole); "full" the network itself, so the trace stands alone without the frame files; "off"
  // writes no trace (no resume, no replay; a run that stops on a signal keeps no checkpoint).
  std::string trace = "slim";
};

struct DomainSection {
  std::array<double, 3> size{10250, 2750, 1500};  // µm, the 1/8 symmetry model
  std::array<int, 3> divisions{28, 7, 4};
  std::string mesh_file;  // domain.mesh: a .feb or .msh file (absolute), instead of size/divisions
  std::string boundary = "LAC";                   // preset name, or "explicit"
  std::map<std::string, v1::BoundaryKind> faces;  // resolved kind of every face set
  std::map<std::string, std::array<double, 3>> displacement;  // of each DISPLACED face set, µm
  // Filled by load_config either way: the mesh itself (read or built once) and its digest, which
  // the physics section and the run id use, so a file holding the built-in box is the same run.
  std::shared_ptr<const geometry::HexMesh> mesh;
  std::string mesh_digest;  // FNV-1a 64 of the Mesh message sent to the services, 16 hex digits
};

struct RunConfig {
  std::string source_path;  // the YAML file it came from
  RunSection run;
  DomainSection domain;
  // What stats.csv and summary.json report per step (geometry/probes.hpp): a box's exx, eyy, ezz
  // and the config's `probes`, resolved, and located on domain.mesh by load_config.
  std::vector<geometry::ProbeSpec> probes;
  std::shared_ptr<const geometry::ProbeSet> probe_set;
  v1::DensityScale density_scale;  // one key, copied into growth and mechanics
  v1::CouplingSettings coupling;   // read by the coupling scheme (orchestrator/coupling/)
  v1::GrowthConfig growth;
  v1::MechanicsConfig mechanics;
  LaunchConfig growth_launch;
  LaunchConfig mechanics_launch;
  // fidelity: the target and the table row it chose, already written into `mechanics` (the
  // choice is made again from the resolved config, which then pins the row's own values).
  std::optional<FidelityChoice> fidelity;
  std::string fidelity_table_file;  // absolute; empty = the shipped table
};

struct LoadOptions {
  std::vector<std::string> overrides;  // "key.path=value", applied in order
  std::string program_dir;             // where angio-run lives: default services are found here
};

// Throws ConfigError (every problem found) or std::runtime_error for an unreadable file.
RunConfig load_config(const std::string& path, const LoadOptions& options);

// The fully resolved configuration (every default filled in) as YAML; load_config of this text
// gives the same configuration back.
std::string resolved_yaml(const RunConfig& config);
// Only the physics (domain, density scale, growth, mechanics, seed, time schedule): what decides
// the results. The run id hashes this, so moving the output directory keeps payloads identical.
std::string physics_yaml(const RunConfig& config);
// Deterministic run id: 16 hex digits of a 64-bit FNV-1a hash of physics_yaml().
std::string make_run_id(const RunConfig& config);

// Boundary presets (model.md §1): symmetry at the MAX faces, free MIN faces, LAC fixes x_min,
// SAC fixes y_min, UNC fixes none. Throws std::invalid_argument for an unknown name.
std::map<std::string, v1::BoundaryKind> boundary_preset(const std::string& name);

// docs/parameters.md: the reference of the config's protocol sections (density_scale, growth,
// mechanics), generated from their annotations.
std::string parameter_reference();

// What the run will roughly need (protocol::estimate_memory of its mesh and fragments), one line.
std::string memory_estimate(const RunConfig& config);

// The end times t_1 .. t_N of the growth steps.
std::vector<double> step_times(const RunSection& run);

}  // namespace angio::orchestrator
