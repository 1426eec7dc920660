#include "orchestrator/config/run_config.hpp"

#include "model/growth_schedule.hpp"

#include <algorithm>
#include <array>
#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>
#include <set>
#include <sstream>

#include "geometry/mesh_files/mesh_file.hpp"
#include "geometry/probes.hpp"
#include "protocol/checkpoint_blob.hpp"
#include "protocol/mesh_codec.hpp"
#include "orchestrator/config/yaml_document.hpp"
#include "orchestrator/fidelity/fidelity_choice.hpp"
#include "protocol/backend_properties.hpp"
#include "protocol/defaults.hpp"
#include "protocol/parameters.hpp"
#include "protocol/resource_limits.hpp"
#include "protocol/transport.hpp"

namespace angio::orchestrator {
namespace {

namespace fs = std::filesystem;
namespace pb = google::protobuf;

constexpr double kInf = std::numeric_limits<double>::infinity();

// A closed or open interval a number must lie in.
struct Range {
  double lo = -kInf;
  double hi = kInf;
  bool lo_open = false;
  bool hi_open = false;
  bool contains(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  std::string describe() const {
    std::ostringstream s;
    s.precision(6);
    if (hi == kInf) {
      s << "must be " << (lo_open ? "> " : ">= ") << lo;
    } else if (lo == -kInf) {
      s << "must be " << (hi_open ? "< " : "<= ") << hi;
    } else {
      s << "must be in " << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]");
    }
    return s.str();
  }
};
const Range kPositive{0, kInf, true, false};

// A field the user does not write (the orchestrator fills it), by its ParameterSpec.
bool hidden(const pb::FieldDescriptor* f) { return protocol::parameter_spec(*f).hidden(); }

// mechanics.backend_properties: a YAML map on the wire as sorted name/value pairs.
bool is_backend_properties(const pb::FieldDescriptor* f) {
  return f->message_type() == v1::BackendProperty::descriptor();
}

// 16 hex digits: how run ids and mesh digests print a 64-bit hash.
std::string hex16(std::uint64_t h) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
  return text;
}

std::string join(const std::vector<std::string>& items, const char* sep = ", ") {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? sep : "") + items[i];
  return out;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string format_double(double v) {
  char buffer[64];
  auto result = std::to_chars(buffer, buffer + sizeof buffer, v);
  std::string s(buffer, result.ptr);
  // Keep it a float to a YAML reader (1 -> 1.0) so the type is visible in the resolved file.
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

// Reads the YAML tree into typed values, remembering every problem with its location.
class Reader {
 public:
  Reader(std::string file, std::set<std::string> overridden)
      : file_(std::move(file)), overridden_(std::move(overridden)) {}

  // A value put into the tree by something other than the file (the fidelity choice): where it
  // is reported from.
  void note_origin(const std::string& path, std::string origin) { origins_[path] = std::move(origin); }

  // Where `path` was written: its --set origin, or file:line:column of `node`.
  std::string where(const std::string& path, const YAML::Node& node) const {
    for (const auto& [o, origin] : origins_) {
      if (path == o || path.rfind(o + ".", 0) == 0) return origin + ":" + path;
    }
    for (const auto& o : overridden_) {
      if (path == o || path.rfind(o + ".", 0) == 0 || o.rfind(path + ".", 0) == 0)
        return "--set:" + path;
    }
    if (!node.IsDefined()) return file_ + ": " + path;
    const YAML::Mark m = node.Mark();
    if (m.is_null()) return file_ + ": " + path;
    return file_ + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1) + ": " +
           path;
  }
  void fail(const std::string& path, const YAML::Node& node, const std::string& reason) {
    problems_.push_back(where(path, node) + ": " + reason);
  }
  const std::vector<std::string>& problems() const { return problems_; }

  // Rejects keys of a map that are not in `allowed`; returns false when `node` is no map.
  bool check_keys(const YAML::Node& node, const std::string& path,
                  const std::vector<std::string>& allowed) {
    if (!node.IsMap()) {
      fail(path, node, "must be a section (a map of keys)");
      return false;
    }
    for (auto it = node.begin(); it != node.end(); ++it) {
      const std::string key = it->first.Scalar();
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end())
        fail(child(path, key), it->first, "unknown key; allowed: " + join(allowed));
    }
    return true;
  }

  // path.key, with a key that is not a plain word (a mutilated file's "  - 4 boundary: ...")
  // quoted, escaped and cut to 60 characters, so the message stays one readable line.
  static std::string child(const std::string& path, const std::string& key) {
    return path.empty() ? printable_key(key) : path + "." + printable_key(key);
  }
  static std::string printable_key(const std::string& key) {
    const bool plain = !key.empty() && std::all_of(key.begin(), key.end(), [](unsigned char c) {
      return std::isalnum(c) || c == '_' || c == '-';
    });
    if (plain) return key;
    std::string out = "\"";
    for (unsigned char c : key.substr(0, 60)) {
      if (c == '"' || c == '\\') out += '\\', out += static_cast<char>(c);
      else if (c < 0x20 || c == 0x7f) out += "\\x" + std::string(1, "0123456789abcdef"[c >> 4]) + "0123456789abcdef"[c & 15];
      else out += static_cast<char>(c);
    }
    return out + (key.size() > 60 ? "...\"" : "\"");
  }

  std::optional<double> number(const YAML::Node& node, const std::string& path,
                               const Range& range = {}) {
    double v = 0;
    if (!node.IsScalar() || !YAML::convert<double>::decode(node, v) || node.Tag() == "!") {
      fail(path, node, "must be a number (got " + describe(node) + ")");
      return std::nullopt;
    }
    if (!std::isfinite(v)) {
      fail(path, node, "must be finite");
      return std::nullopt;
    }
    if (!range.contains(v)) {
      fail(path, node, range.describe() + " (got " + node.Scalar() + ")");
      return std::nullopt;
    }
    return v;
  }

  std::optional<std::uint64_t> integer(const YAML::Node& node, const std::string& path,
                                       const Range& range, std::uint64_t max) {
    const std::string s = node.IsScalar() ? node.Scalar() : std::string();
    std::uint64_t v = 0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (!node.IsScalar() || s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size()) {
      fail(path, node, "must be a non-negative integer (got " + describe(node) + ")");
      return std::nullopt;
    }
    if (v > max || !range.contains(static_cast<double>(v))) {
      Range shown = range;
      shown.hi = std::min(range.hi, static_cast<double>(max));
      fail(path, node, shown.describe() + " (got " + s + ")");
      return std::nullopt;
    }
    return v;
  }

  std::optional<bool> boolean(const YAML::Node& node, const std::string& path) {
    bool v = false;
    if (!node.IsScalar() || !YAML::convert<bool>::decode(node, v)) {
      fail(path, node, "must be true or false (got " + describe(node) + ")");
      return std::nullopt;
    }
    return v;
  }

  std::optional<std::string> text(const YAML::Node& node, const std::string& path) {
    if (!node.IsScalar()) {
      fail(path, node, "must be a string (got " + describe(node) + ")");
      return std::nullopt;
    }
    return node.Scalar();
  }

  std::optional<std::vector<double>> numbers(const YAML::Node& node, const std::string& path,
                                             int length, const Range& range = {}) {
    if (!node.IsSequence() || (length >= 0 && static_cast<int>(node.size()) != length)) {
      fail(path, node,
           length >= 0 ? "must be a list of " + std::to_string(length) + " numbers"
                       : "must be a list of numbers");
      return std::nullopt;
    }
    std::vector<double> out;
    for (std::size_t i = 0; i < node.size(); ++i) {
      auto v = number(node[i], path + "[" + std::to_string(i) + "]", range);
      if (!v) return std::nullopt;
      out.push_back(*v);
    }
    return out;
  }

  static std::string describe(const YAML::Node& node) {
    if (node.IsScalar()) return "'" + node.Scalar() + "'";
    if (node.IsSequence()) return "a list";
    if (node.IsMap()) return "a section";
    return "nothing";
  }

  // Overlays a YAML map on a protocol message, field by field, by reflection: YAML keys are the
  // proto field names, so the schema has one definition (messages.proto).
  void read_message(const YAML::Node& node, const std::string& path, pb::Message* message,
                    const std::vector<std::string>& extra_keys = {}) {
    const pb::Descriptor* d = message->GetDescriptor();
    std::vector<std::string> allowed;
    for (int i = 0; i < d->field_count(); ++i) {
      const std::string name = d->field(i)->name();
      if (!hidden(d->field(i))) allowed.push_back(name);
    }
    allowed.insert(allowed.end(), extra_keys.begin(), extra_keys.end());
    if (!check_keys(node, path, allowed)) return;
    for (auto it = node.begin(); it != node.end(); ++it) {
      const std::string key = it->first.Scalar();
      const pb::FieldDescriptor* f = d->FindFieldByName(key);
      if (f == nullptr || hidden(f) || is_backend_properties(f)) continue;  // properties: read_properties
      read_field(it->second, child(path, key), message, f);
    }
  }

 private:
  // Only parses: ranges, lengths and cross-field rules are checked afterwards on the whole
  // message by protocol::validate_parameters, the same code each service runs at Init.
  void read_field(const YAML::Node& node, const std::string& path, pb::Message* message,
                  const pb::FieldDescriptor* f) {
    const pb::Reflection* r = message->GetReflection();
    written_[path] = node;
    if (f->is_repeated()) {
      if (f->cpp_type() != pb::FieldDescriptor::CPPTYPE_DOUBLE) {
        fail(path, node, "cannot be set from a config");
        return;
      }
      auto values = numbers(node, path, -1);
      if (!values) return;
      r->ClearField(message, f);
      for (double v : *values) r->AddDouble(message, f, v);
      return;
    }
    switch (f->cpp_type()) {
      case pb::FieldDescriptor::CPPTYPE_DOUBLE:
        if (auto v = number(node, path)) r->SetDouble(message, f, *v);
        break;
      case pb::FieldDescriptor::CPPTYPE_UINT32:
        if (auto v = integer(node, path, {}, std::numeric_limits<std::uint32_t>::max()))
          r->SetUInt32(message, f, static_cast<std::uint32_t>(*v));
        break;
      case pb::FieldDescriptor::CPPTYPE_UINT64:
        if (auto v = integer(node, path, {}, std::numeric_limits<std::uint64_t>::max()))
          r->SetUInt64(message, f, *v);
        break;
      case pb::FieldDescriptor::CPPTYPE_BOOL:
        if (auto v = boolean(node, path)) r->SetBool(message, f, *v);
        break;
      case pb::FieldDescriptor::CPPTYPE_STRING:
        if (auto v = text(node, path)) {
          if (v->empty()) fail(path, node, "must not be empty");
          else r->SetString(message, f, *v);
        }
        break;
      case pb::FieldDescriptor::CPPTYPE_ENUM:
        read_enum(node, path, message, f);
        break;
      case pb::FieldDescriptor::CPPTYPE_MESSAGE:
        read_message(node, path, r->MutableMessage(message, f));
        break;
      default:
        fail(path, node, "cannot be set from a config");
    }
  }

  void read_enum(const YAML::Node& node, const std::string& path, pb::Message* message,
                 const pb::FieldDescriptor* f) {
    auto v = text(node, path);
    if (!v) return;
    std::vector<std::string> names;
    const pb::EnumDescriptor* e = f->enum_type();
    for (int i = 0; i < e->value_count(); ++i) {
      const std::string name = lower(e->value(i)->name());
      if (name.find("unspecified") != std::string::npos) continue;
      if (name == lower(*v)) {
        message->GetReflection()->SetEnumValue(message, f, e->value(i)->number());
        return;
      }
      names.push_back(name);
    }
    fail(path, node, "unknown value '" + *v + "'; allowed: " + join(names));
  }

 public:
  // Reports the problems of a validated section where the user wrote the value (or its closest
  // written parent; a default that fails a rule is reported at the path alone).
  void report(const std::vector<protocol::ParameterProblem>& found) {
    for (const auto& p : found) fail(p.path, written_node(p.path), p.reason);
  }

 private:
  YAML::Node written_node(std::string path) const {
    if (const auto bracket = path.find('['); bracket != std::string::npos) path.resize(bracket);
    for (;;) {
      if (const auto it = written_.find(path); it != written_.end()) return it->second;
      const auto dot = path.rfind('.');
      if (dot == std::string::npos) return YAML::Node(YAML::NodeType::Undefined);
      path.resize(dot);
    }
  }

  std::map<std::string, std::string> origins_;
  std::string file_;
  std::set<std::string> overridden_;
  std::vector<std::string> problems_;
  std::map<std::string, YAML::Node> written_;  // every protocol field the YAML set, by path
};

// --- overrides -------------------------------------------------------------------------------

// Every part, the empty ones included ("a..b", "a.b." have one), so that they can be refused.
std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> parts;
  std::size_t begin = 0;
  for (std::size_t dot; (dot = path.find('.', begin)) != std::string::npos; begin = dot + 1)
    parts.push_back(path.substr(begin, dot - begin));
  parts.push_back(path.substr(begin));
  return parts;
}

// `--set domain.mesh=F` on a box config swaps the mesh: the file's domain.size and
// domain.divisions go (the file gives the shape), unless they were set on the command line too,
// which is then the contradiction the reader reports.
void drop_box_for_overridden_mesh(YAML::Node& root, const std::set<std::string>& overridden) {
  if (!overridden.count("domain.mesh") || !root["domain"].IsMap()) return;
  YAML::Node domain = root["domain"];
  for (const char* key : {"size", "divisions"})
    if (!overridden.count(std::string("domain.") + key)) domain.remove(key);
}

// Applies "a.b.c=value" to the tree; the value is parsed as YAML (so lists and numbers work).
void apply_override(YAML::Node& root, const std::string& text, std::set<std::string>& paths,
                    std::vector<std::string>& problems) {
  const auto eq = text.find('=');
  const std::string key = text.substr(0, eq);
  if (eq == std::string::npos || key.empty()) {
    problems.push_back("--set:" + text + ": expected key.path=value");
    return;
  }
  const auto parts = split_path(key);
  for (const auto& p : parts) {
    if (p.empty()) {
      problems.push_back("--set:" + key + ": empty key in the path");
      return;
    }
  }
  YAML::Node value;
  try {
    value = YAML::Load(text.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    problems.push_back("--set:" + key + ": value is not valid YAML (" + e.msg + ")");
    return;
  }
  if (!value.IsDefined() || value.IsNull()) {
    problems.push_back("--set:" + key + ": missing value");
    return;
  }
  const std::size_t before = problems.size();
  check_written_as_read(
      value, key, [](const std::string& p, const YAML::Node&) { return "--set:" + p; }, problems);
  if (problems.size() > before) return;
  YAML::Node node = root;
  std::string walked;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    walked = walked.empty() ? parts[i] : walked + "." + parts[i];
    YAML::Node next = node[parts[i]];
    if (!next.IsDefined() || next.IsNull()) {
      node[parts[i]] = YAML::Node(YAML::NodeType::Map);
      next.reset(node[parts[i]]);
    } else if (!next.IsMap()) {
      problems.push_back("--set:" + key + ": " + walked + " is not a section");
      return;
    }
    node.reset(next);
  }
  node[parts.back()] = value;
  paths.insert(key);
}

// --- sections --------------------------------------------------------------------------------

// A key written with a value (a missing key or `key:` with nothing after it is absent).
bool present(const YAML::Node& node) { return node.IsDefined() && !node.IsNull(); }

const YAML::Node child_of(const YAML::Node& map, const char* key) {
  return map.IsMap() ? map[key] : YAML::Node();
}

// run.<key>: one of a few words.
void read_word(Reader& in, const YAML::Node& node, const char* key,
               const std::vector<std::string>& allowed, std::string& out) {
  const std::string path = std::string("run.") + key;
  if (auto n = node[key]) {
    if (auto v = in.text(n, path)) {
      if (std::find(allowed.begin(), allowed.end(), *v) == allowed.end())
        in.fail(path, n, "unknown value '" + *v + "'; allowed: " + join(allowed));
      else
        out = *v;
    }
  }
}

void read_run(Reader& in, const YAML::Node& node, RunSection& run) {
  if (!present(node)) return;
  if (node.IsMap() && node["trace_network"]) {  // renamed: say so rather than "unknown key"
    in.fail("run.trace_network", node["trace_network"],
            "renamed: use run.trace: slim (what 'reference' was), full or off");
    return;
  }
  if (!in.check_keys(node, "run",
                     {"output_dir", "seed", "end_time", "time_steps", "dt", "output_interval",
                      "checkpoint_interval", "trace"}))
    return;
  if (auto n = node["output_dir"]) {
    if (auto v = in.text(n, "run.output_dir")) {
      if (v->empty()) in.fail("run.output_dir", n, "must not be empty");
      run.output_dir = *v;
    }
  }
  if (auto n = node["seed"])
    if (auto v = in.integer(n, "run.seed", {}, std::numeric_limits<std::uint64_t>::max()))
      run.seed = *v;
  if (auto n = node["end_time"])
    if (auto v = in.number(n, "run.end_time", kPositive)) run.end_time = *v;
  read_word(in, node, "time_steps", {"published", "fixed"}, run.time_steps);
  if (auto n = node["dt"])
    if (auto v = in.number(n, "run.dt", kPositive)) run.dt = *v;
  if (auto n = node["output_interval"])
    if (auto v = in.integer(n, "run.output_interval", {1, kInf}, 1u << 30)) run.output_interval = *v;
  if (auto n = node["checkpoint_interval"])
    if (auto v = in.integer(n, "run.checkpoint_interval", {}, 1u << 30))
      run.checkpoint_interval = *v;
  read_word(in, node, "trace", {"slim", "full", "off"}, run.trace);
  // Resume replays trace.pb up to the checkpoint: without a trace a checkpoint cannot be used.
  if (run.trace == "off" && run.checkpoint_interval > 0)
    in.fail("run.checkpoint_interval", node["checkpoint_interval"],
            "needs a trace (resume replays trace.pb up to the checkpoint); set run.trace: slim or "
            "full, or run.checkpoint_interval: 0");
}

const std::vector<std::string> kFaceNames{"x_min", "x_max", "y_min", "y_max", "z_min", "z_max"};

// The names a boundary map may use: the box's six faces, or the face sets of the mesh file.
std::vector<std::string> face_set_names(const DomainSection& domain) {
  if (!domain.mesh || domain.mesh_file.empty()) return kFaceNames;
  std::vector<std::string> names;
  for (const auto& f : domain.mesh->face_sets) names.push_back(f.name);
  return names;
}

std::string joined(const std::vector<std::string>& names) { return names.empty() ? "(none)" : join(names); }

// domain.mesh: read the file now, so a bad mesh is reported with the config's other problems and
// before any service starts. Relative paths are the config file's folder's.
void read_mesh_file(Reader& in, const YAML::Node& n, DomainSection& domain, const std::string& config_path) {
  auto file = in.text(n, "domain.mesh");
  if (!file) return;
  fs::path p(*file);
  if (p.is_relative()) p = fs::absolute(fs::path(config_path)).parent_path() / p;
  try {
    domain.mesh = std::make_shared<const geometry::HexMesh>(geometry::read_mesh_file(p.lexically_normal().string()));
    domain.mesh_file = p.lexically_normal().string();
  } catch (const geometry::MeshFileError& e) {
    in.fail("domain.mesh", n, e.what());
  }
}

void read_boundary_map(Reader& in, const YAML::Node& b, DomainSection& domain) {
  const std::vector<std::string> names = face_set_names(domain);
  domain.boundary = "explicit";
  domain.faces.clear();
  domain.displacement.clear();
  for (const auto& face : names) domain.faces[face] = v1::FREE;
  for (auto it = b.begin(); it != b.end(); ++it) {
    const std::string face = it->first.Scalar();
    const std::string path = Reader::child("domain.boundary", face);
    if (std::find(names.begin(), names.end(), face) == names.end()) {
      in.fail(path, it->first, std::string(domain.mesh_file.empty() ? "not a face of the box" : "not a face set of the mesh file") +
                                   "; its face sets: " + joined(names));
      continue;
    }
    if (it->second.IsMap()) {  // {displacement: [ux, uy, uz]}: moved there and held
      if (!in.check_keys(it->second, path, {"displacement"}) || !it->second["displacement"]) {
        if (!it->second["displacement"]) in.fail(path, it->second, "a map here is {displacement: [ux, uy, uz]} (µm)");
        continue;
      }
      if (auto v = in.numbers(it->second["displacement"], path + ".displacement", 3)) {
        domain.faces[face] = v1::DISPLACED;
        domain.displacement[face] = {(*v)[0], (*v)[1], (*v)[2]};
      }
      continue;
    }
    auto kind = in.text(it->second, path);
    if (!kind) continue;
    const std::string k = lower(*kind);
    if (k == "free") domain.faces[face] = v1::FREE;
    else if (k == "symmetry") domain.faces[face] = v1::SYMMETRY;
    else if (k == "fixed") domain.faces[face] = v1::FIXED;
    else in.fail(path, it->second, "unknown kind '" + *kind + "'; allowed: free, symmetry, fixed, or {displacement: [ux, uy, uz]}");
  }
}

// Without a boundary key the default preset (set by read_domain) stands.
void read_boundary(Reader& in, const YAML::Node& b, DomainSection& domain) {
  if (!b) return;
  if (b.IsMap()) return read_boundary_map(in, b, domain);
  const std::string name = b.Scalar();
  try {
    domain.faces = boundary_preset(name);
    domain.boundary = name;
  } catch (const std::invalid_argument&) {
    in.fail("domain.boundary", b, "unknown preset '" + name + "'; allowed: LAC, SAC, UNC, or a map face: kind");
  }
}

// A preset names the box's faces: a mesh file must have them. A symmetry set must be a plane of
// constant x, y or z (its images and its constraint need the plane).
void check_face_sets(Reader& in, const YAML::Node& node, const DomainSection& domain) {
  if (!domain.mesh) return;
  const YAML::Node b = child_of(node, "boundary");
  for (const auto& [face, kind] : domain.faces) {
    const geometry::FaceSet* set = domain.mesh->find_face_set(face);
    if (!set) {
      in.fail(b ? "domain.boundary" : "domain.mesh", b ? b : child_of(node, "mesh"),
              "the preset '" + domain.boundary + "' needs a face set '" + face + "', which the mesh file does not have; its face sets: " +
                  joined(face_set_names(domain)) + " (or give domain.boundary as a map of them)");
      return;
    }
    if (kind == v1::SYMMETRY && !geometry::face_set_plane(*domain.mesh, *set))
      in.fail("domain.boundary." + face, b && b.IsMap() ? b[face] : b,
              "a symmetry face set must lie in a plane; '" + face + "' does not");
  }
}

// The sprouts' mirror images are the 2^k reflections only when the planes are orthogonal (sets
// on one plane count once); planes at other angles, or two parallel ones, are refused.
void check_symmetry_planes_meet_at_right_angles(Reader& in, const YAML::Node& b, const DomainSection& domain) {
  std::vector<std::pair<std::string, geometry::Plane>> planes;
  for (const auto& [face, kind] : domain.faces) {
    const geometry::FaceSet* set = domain.mesh->find_face_set(face);
    const auto p = kind == v1::SYMMETRY && set ? geometry::face_set_plane(*domain.mesh, *set) : std::nullopt;
    if (!p) continue;
    for (const auto& [other, q] : planes) {
      const double c = std::abs(p->normal.dot(q.normal));
      if (!geometry::same_plane(*p, q) && c > 1e-9)
        in.fail("domain.boundary." + face, b && b.IsMap() ? b[face] : b,
                "the symmetry planes '" + other + "' and '" + face + "' meet at " +
                    format_double(std::round(std::acos(std::min(1.0, c)) * 180 / M_PI * 1e3) / 1e3) +
                    "° (or are parallel): only mutually orthogonal symmetry planes are supported");
    }
    planes.emplace_back(face, *p);
  }
}

void read_domain(Reader& in, const YAML::Node& node, DomainSection& domain, const std::string& config_path) {
  domain.faces = boundary_preset(domain.boundary);
  if (!present(node)) return;
  if (!in.check_keys(node, "domain", {"size", "divisions", "boundary", "mesh"})) return;
  if (auto n = node["mesh"]) {
    for (const char* key : {"size", "divisions"})
      if (node[key]) in.fail(std::string("domain.") + key, node[key], "not with domain.mesh: the mesh file gives the gel's shape");
    read_mesh_file(in, n, domain, config_path);
  }
  if (auto n = node["size"])
    if (auto v = in.numbers(n, "domain.size", 3, kPositive))
      for (int i = 0; i < 3; ++i) domain.size[i] = (*v)[i];
  if (auto n = node["divisions"]) {
    if (!n.IsSequence() || n.size() != 3) {
      in.fail("domain.divisions", n, "must be a list of 3 integers");
    } else {
      for (int i = 0; i < 3; ++i) {
        if (auto v = in.integer(n[i], "domain.divisions[" + std::to_string(i) + "]", {1, kInf}, 4096))
          domain.divisions[i] = static_cast<int>(*v);
      }
    }
  }
  if (node["mesh"] && !domain.mesh) return;  // the file's problem is reported; nothing to check against
  read_boundary(in, node["boundary"], domain);
  check_face_sets(in, node, domain);
}

// --- probes (geometry/probes.hpp) ---------------------------------------------------------------

// A probe's point: [x, y, z] in µm (reference coordinates) or the name of a face set or node set.
std::optional<geometry::ProbePoint> read_probe_point(Reader& in, const YAML::Node& n, const std::string& path) {
  if (n.IsScalar()) return geometry::ProbePoint{geometry::Vec3::Zero(), n.Scalar()};
  auto v = in.numbers(n, path, 3);
  if (!v) return std::nullopt;
  return geometry::ProbePoint{geometry::Vec3((*v)[0], (*v)[1], (*v)[2]), ""};
}

// NAME: {KIND: WHERE[, direction: [dx, dy, dz]]}, WHERE one point for displacement, [a, b] else.
std::optional<geometry::ProbeSpec> read_probe(Reader& in, const std::string& name, const YAML::Node& n,
                                              const std::string& path) {
  if (!in.check_keys(n, path, {"displacement", "distance", "strain", "contraction", "direction"})) return std::nullopt;
  geometry::ProbeSpec spec;
  spec.name = name;
  int kinds = 0;
  YAML::Node where;
  for (auto it = n.begin(); it != n.end(); ++it)
    if (auto k = geometry::probe_kind_from_name(it->first.Scalar())) spec.kind = *k, where = it->second, ++kinds;
  if (kinds != 1) {
    in.fail(path, n, "needs exactly one of displacement, distance, strain, contraction");
    return std::nullopt;
  }
  const std::string wpath = path + "." + geometry::probe_kind_name(spec.kind);
  if (spec.kind == geometry::ProbeKind::Displacement) {
    auto a = read_probe_point(in, where, wpath);
    if (!a) return std::nullopt;
    spec.a = *a;
  } else {
    if (!where.IsSequence() || where.size() != 2) {
      in.fail(wpath, where, "must be a list of two points, each [x, y, z] or the name of a face set or node set");
      return std::nullopt;
    }
    auto a = read_probe_point(in, where[0], wpath + "[0]"), b = read_probe_point(in, where[1], wpath + "[1]");
    if (!a || !b) return std::nullopt;
    spec.a = *a, spec.b = *b;
  }
  if (auto d = n["direction"]) {
    if (spec.kind == geometry::ProbeKind::Displacement || spec.kind == geometry::ProbeKind::Distance) {
      in.fail(path + ".direction", d, "only strain and contraction probes have a direction");
      return std::nullopt;
    }
    auto v = in.numbers(d, path + ".direction", 3);
    if (!v) return std::nullopt;
    spec.direction = geometry::Vec3((*v)[0], (*v)[1], (*v)[2]);
  }
  return spec;
}

// The probes: a box's exx, eyy, ezz (model.md §1) and then the config's own, one of which with
// the same name replaces the default in place. Located on the mesh once it exists (check_probes).
void read_probes(Reader& in, const YAML::Node& node, std::vector<geometry::ProbeSpec>& probes) {
  if (!present(node)) return;
  if (!node.IsMap()) return in.fail("probes", node, "must be a map of probe name: {kind: points}");
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string name = it->first.Scalar(), path = Reader::child("probes", name);
    if (name.empty() || !std::all_of(name.begin(), name.end(), [](unsigned char c) { return std::isalnum(c) || c == '_'; })) {
      in.fail(path, it->first, "a probe name is letters, digits and _ (it names stats.csv columns)");
      continue;
    }
    if (auto spec = read_probe(in, name, it->second, path)) probes.push_back(*spec);
  }
}

void check_probes(Reader& in, const YAML::Node& root, RunConfig& c) {
  std::vector<geometry::ProbeSpec> probes;
  if (c.domain.mesh->divisions[0] > 0)  // the built-in box, or a file holding one (box_divisions)
    probes = geometry::box_probes(*c.domain.mesh);
  for (const auto& own : c.probes) {
    auto same = std::find_if(probes.begin(), probes.end(), [&](const auto& p) { return p.name == own.name; });
    if (same != probes.end()) *same = own;
    else probes.push_back(own);
  }
  try {
    c.probe_set = std::make_shared<const geometry::ProbeSet>(*c.domain.mesh, probes);
    c.probes = probes;
  } catch (const geometry::ProbeError& e) {
    const YAML::Node p = child_of(root, "probes");
    in.fail(Reader::child("probes", e.probe), p.IsMap() && p[e.probe] ? p[e.probe] : p, e.what());
  }
}

bool is_executable(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
}

// Finds the program of a spawn command: a bare name next to angio-run first, then on PATH; a
// path with a slash relative to the config file's folder.
std::optional<std::string> resolve_program(const std::string& name, const std::string& program_dir,
                                           const std::string& config_path) {
  if (name.find('/') != std::string::npos) {
    fs::path p(name);
    if (p.is_relative()) p = fs::absolute(fs::path(config_path)).parent_path() / p;
    if (is_executable(p)) return fs::weakly_canonical(p).string();
    return std::nullopt;
  }
  if (!program_dir.empty() && is_executable(fs::path(program_dir) / name))
    return (fs::path(program_dir) / name).string();
  const char* path_env = std::getenv("PATH");
  std::stringstream dirs(path_env ? path_env : "");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (!dir.empty() && is_executable(fs::path(dir) / name)) return (fs::path(dir) / name).string();
  }
  return std::nullopt;
}

// launch.curve: {server_public_key: FILE, client_secret_key: FILE}, files relative to the config.
// Only for connect mode: a spawned service is keyed by the run itself (service_link.cpp).
void read_curve(Reader& in, const YAML::Node& node, const std::string& path, LaunchConfig& launch,
                const std::string& config_path) {
  if (!in.check_keys(node, path, {"server_public_key", "client_secret_key"})) return;
  if (!launch.connect()) {
    in.fail(path, node, "CurveZMQ keys are for a connection to a remote service (launch.endpoint); "
                        "a spawned service given a bind gets CURVE keys made for each run");
    return;
  }
  auto key_file = [&](const char* key, std::string& file, auto&& use) {
    const YAML::Node n = node[key];
    if (!present(n)) return;
    const auto v = in.text(n, path + "." + key);
    if (!v) return;
    fs::path p(*v);
    if (p.is_relative()) p = fs::absolute(fs::path(config_path)).parent_path() / p;
    file = p.lexically_normal().string();
    try {
      use(protocol::read_curve_key_file(file));
    } catch (const std::exception& e) {
      in.fail(path + "." + key, n, e.what());
    }
  };
  if (!present(node["server_public_key"])) {
    in.fail(path + ".server_public_key", node, "required: the file with the service's public key");
    return;
  }
  key_file("server_public_key", launch.curve_server_public_key_file,
           [&](const std::string& k) { launch.curve.server_public = k; });
  key_file("client_secret_key", launch.curve_client_secret_key_file, [&](const std::string& k) {
    launch.curve.client_secret = k;
    launch.curve.client_public = protocol::curve_public_key(k);
  });
}

void read_launch(Reader& in, const YAML::Node& node, const std::string& path,
                 const std::string& default_program, LaunchConfig& launch,
                 const LoadOptions& options, const std::string& config_path) {
  YAML::Node command_node(YAML::NodeType::Undefined);
  bool has_command = false;
  if (present(node) &&
      in.check_keys(node, path,
                    {"command", "endpoint", "bind", "silence_timeout", "call_timeout",
                     "start_timeout", "heartbeat_interval", "curve"})) {
    if (auto n = node["endpoint"]) {
      if (auto v = in.text(n, path + ".endpoint")) {
        try {
          protocol::check_endpoint(*v);
          launch.endpoint = *v;
        } catch (const std::exception& e) {
          in.fail(path + ".endpoint", n, e.what());
        }
      }
    }
    if (auto n = node["bind"]) {
      if (auto v = in.text(n, path + ".bind")) {
        try {
          protocol::check_endpoint(*v);
          launch.bind = *v;
        } catch (const std::exception& e) {
          in.fail(path + ".bind", n, e.what());
        }
      }
    }
    if (present(node["command"])) {
      has_command = true;
      command_node.reset(node["command"]);
      if (command_node.IsScalar()) {
        launch.command = {command_node.Scalar()};
      } else if (command_node.IsSequence() && command_node.size() > 0) {
        launch.command.clear();
        for (std::size_t i = 0; i < command_node.size(); ++i) {
          auto v = in.text(command_node[i], path + ".command[" + std::to_string(i) + "]");
          launch.command.push_back(v.value_or(""));
        }
      } else {
        in.fail(path + ".command", command_node, "must be a non-empty list of strings");
      }
    }
    const std::pair<const char*, double*> times[] = {
        {"silence_timeout", &launch.silence_timeout},
        {"call_timeout", &launch.call_timeout},
        {"start_timeout", &launch.start_timeout},
        {"heartbeat_interval", &launch.heartbeat_interval}};
    for (const auto& [key, target] : times) {
      if (auto n = node[key])
        if (auto v = in.number(n, path + "." + key, kPositive)) *target = *v;
    }
    if (launch.heartbeat_interval >= launch.silence_timeout)
      in.fail(path + ".heartbeat_interval", node, "must be shorter than silence_timeout");
    if (!launch.endpoint.empty() && (has_command || !launch.bind.empty())) {
      in.fail(path + ".endpoint", node["endpoint"],
              "connect to an endpoint or spawn a command (with bind), not both");
      return;
    }
    if (present(node["curve"])) read_curve(in, node["curve"], path + ".curve", launch, config_path);
  }
  if (launch.connect()) {
    launch.command.clear();
    return;
  }
  if (launch.command.empty()) launch.command = {default_program};
  if (launch.command[0].empty()) return;  // already reported
  if (auto program = resolve_program(launch.command[0], options.program_dir, config_path)) {
    launch.command[0] = *program;
  } else {
    in.fail(path + ".command", has_command ? command_node : node,
            "executable '" + launch.command[0] + "' not found" +
                (launch.command[0].find('/') == std::string::npos
                     ? " next to angio-run (" + options.program_dir + ") or on PATH"
                     : ""));
  }
}

// The chosen backend's properties: a built-in backend's declared ones with their defaults filled
// in (so the run records every value it ran with), or a replacement's as written.
void read_properties(Reader& in, const YAML::Node& node, v1::MechanicsConfig& m) {
  m.clear_backend_properties();
  if (auto declared = protocol::builtin_backend_properties(m.backend())) {
    if (present(node)) in.read_message(node, "mechanics.backend_properties", declared.get());
    for (auto& p : protocol::properties_of(*declared)) *m.add_backend_properties() = std::move(p);
    return;
  }
  if (!present(node)) return;
  if (!node.IsMap()) return in.fail("mechanics.backend_properties", node, "must be a map of name: value");
  std::map<std::string, std::string> given;
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string key = it->first.Scalar();
    if (auto v = in.text(it->second, "mechanics.backend_properties." + key)) given[key] = *v;
  }
  for (const auto& [name, value] : given) {
    auto* p = m.add_backend_properties();
    p->set_name(name);
    p->set_value(value);
  }
}

void read_service(Reader& in, const YAML::Node& node, const char* name, pb::Message* section,
                  LaunchConfig& launch, const LoadOptions& options, const std::string& path) {
  if (present(node)) in.read_message(node, name, section, {"launch"});
  if (auto* m = dynamic_cast<v1::MechanicsConfig*>(section)) read_properties(in, child_of(node, "backend_properties"), *m);
  read_launch(in, child_of(node, "launch"), std::string(name) + ".launch",
              std::string("angio-") + name, launch, options, path);
}

// --- fidelity (orchestrator/fidelity/) ----------------------------------------------------------

// The node at path parts[i..] under `section` (undefined when absent); const access, so that
// nothing is inserted and the node keeps its file position.
YAML::Node node_at(const YAML::Node& section, const std::vector<std::string>& parts, std::size_t i = 0) {
  if (i == parts.size()) return section;
  if (!section.IsDefined() || !section.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  const YAML::Node child = section[parts[i]];
  return node_at(child, parts, i + 1);
}

// What the scene fixes itself of the table's mechanics keys: a value written (file or --set).
std::map<std::string, PinnedValue> pinned_mechanics(const Reader& in, const YAML::Node& mechanics,
                                                    const FidelityTable& table) {
  std::map<std::string, PinnedValue> pinned;
  for (const auto& row : table.rows)
    for (const auto& [path, value] : row.settings) {
      const YAML::Node n = node_at(mechanics, split_path(path));
      if (present(n) && !pinned.count(path))
        pinned[path] = {n.IsScalar() ? n.Scalar() : YAML::Dump(n), in.where("mechanics." + path, n)};
    }
  return pinned;
}

// Writes the chosen row's settings into the tree's mechanics section, each reported as the
// row's if it is refused later (a user's table may hold a value this build does not accept).
void apply_fidelity_row(Reader& in, YAML::Node& root, const FidelityRow& row) {
  if (!present(root["mechanics"])) root["mechanics"] = YAML::Node(YAML::NodeType::Map);
  for (const auto& [path, value] : row.settings) {
    YAML::Node n = root["mechanics"];
    const auto parts = split_path(path);
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
      if (!present(n[parts[i]])) n[parts[i]] = YAML::Node(YAML::NodeType::Map);
      n.reset(n[parts[i]]);
    }
    n[parts.back()] = YAML::Load(value);
    in.note_origin("mechanics." + path, "fidelity '" + row.name + "'");
  }
}

// fidelity.table: a table file of the user's, relative to the config; false after a problem.
bool read_fidelity_table(Reader& in, const YAML::Node& node, const std::string& config_path, std::string& table_file,
                         FidelityTable& table) {
  const auto file = in.text(node, "fidelity.table");
  if (!file) return false;
  table_file = fs::absolute(fs::path(config_path).parent_path() / *file).lexically_normal().string();
  std::ifstream f(table_file);
  std::stringstream text;
  text << f.rdbuf();
  try {
    if (!f) throw std::invalid_argument(table_file + ": cannot be read");
    table = parse_fidelity_table(text.str(), table_file);
    return true;
  } catch (const std::invalid_argument& e) {
    in.fail("fidelity.table", node, e.what());
    return false;
  }
}

// fidelity: {contraction_error: E, displacement_error: E, table: FILE}: the cheapest setting of
// the table that meets the target (orchestrator/fidelity/fidelity_choice.hpp), put into the tree
// before the mechanics section is read, so that it is validated like anything written.
std::optional<FidelityChoice> read_fidelity(Reader& in, YAML::Node& root, const std::string& config_path,
                                            std::string& table_file) {
  const YAML::Node node = static_cast<const YAML::Node&>(root)["fidelity"];  // const: inserts nothing
  if (!present(node) || !in.check_keys(node, "fidelity", {"contraction_error", "displacement_error", "table"}))
    return std::nullopt;
  FidelityTarget target;
  if (present(node["contraction_error"])) target.contraction_error = in.number(node["contraction_error"], "fidelity.contraction_error", kPositive);
  if (present(node["displacement_error"])) target.displacement_error = in.number(node["displacement_error"], "fidelity.displacement_error", kPositive);
  if (!present(node["contraction_error"]) && !present(node["displacement_error"]))
    in.fail("fidelity", node, "needs contraction_error (max |Δε| of the box, strain units) or displacement_error (max |Δu| / max |u|)");
  if (!target.contraction_error && !target.displacement_error) return std::nullopt;
  const FidelityTable* table = &shipped_fidelity_table();
  FidelityTable own;
  if (present(node["table"])) {
    if (!read_fidelity_table(in, node["table"], config_path, table_file, own)) return std::nullopt;
    table = &own;
  }
  try {
    FidelityChoice choice = choose_fidelity(*table, target, pinned_mechanics(in, root["mechanics"], *table));
    apply_fidelity_row(in, root, choice.chosen);
    return choice;
  } catch (const FidelityRefused& e) {
    const char* key = target.contraction_error ? "contraction_error" : "displacement_error";
    in.fail(std::string("fidelity.") + key, node[key], e.what());
    return std::nullopt;
  }
}

void emit_fidelity(YAML::Emitter& out, const RunConfig& c) {
  const FidelityTarget& t = c.fidelity->target;
  out << YAML::Key << "fidelity" << YAML::Value << YAML::BeginMap;
  if (t.contraction_error) out << YAML::Key << "contraction_error" << YAML::Value << format_double(*t.contraction_error);
  if (t.displacement_error) out << YAML::Key << "displacement_error" << YAML::Value << format_double(*t.displacement_error);
  if (!c.fidelity_table_file.empty()) out << YAML::Key << "table" << YAML::Value << YAML::DoubleQuoted << c.fidelity_table_file;
  out << YAML::EndMap;
}

// --- resource limits (protocol/resource_limits.hpp) ---------------------------------------------

std::string count_text(double n) {
  char text[32];
  std::snprintf(text, sizeof text, n < 1e15 ? "%.0f" : "%.3g", n);
  return text;
}

// Before the box is built (its size is checked first) from its divisions; a file's from its mesh.
std::uint64_t element_count(const DomainSection& d) {
  if (d.mesh) return d.mesh->element_count();
  return std::uint64_t(d.divisions[0]) * std::uint64_t(d.divisions[1]) * std::uint64_t(d.divisions[2]);
}

std::uint64_t node_count(const DomainSection& d) {
  if (d.mesh) return d.mesh->node_count();
  return std::uint64_t(d.divisions[0] + 1) * std::uint64_t(d.divisions[1] + 1) * std::uint64_t(d.divisions[2] + 1);
}

double gel_volume(const DomainSection& d) {
  if (!d.mesh) return d.size[0] * d.size[1] * d.size[2];
  double v = 0;
  for (std::size_t e = 0; e < d.mesh->element_count(); ++e) v += geometry::hex8_volume(d.mesh->element_coordinates(e));
  return v;
}

// The mesh both services get and its digest: what the physics section names.
void complete_domain(DomainSection& d) {
  if (!d.mesh)
    d.mesh = std::make_shared<const geometry::HexMesh>(geometry::make_box_mesh(
        geometry::Vec3::Zero(), geometry::Vec3(d.size[0], d.size[1], d.size[2]), d.divisions));
  d.mesh_digest = hex16(checkpoint::fnv1a64(protocol::to_proto(*d.mesh).SerializeAsString()));  // no maps: deterministic
}

// How many growth steps the schedule has (fixed) or at most has (published), as a double: a
// mistyped dt may ask for more than any integer type holds.
double step_count(const RunSection& run) {
  if (run.time_steps == "fixed") return std::ceil(run.end_time / run.dt - 1e-12);
  return model::published_step_count_bound(run.end_time);
}

// The fragments growth will seed: fragment_count, or the seeding density over the gel's volume
// (µm³; 1 ml = 1e12 µm³), as growth_model.cpp computes it.
double seeded_fragments(const RunConfig& c) {
  if (c.growth.fragment_count() > 0) return c.growth.fragment_count();
  return std::round(c.growth.seeding_density_per_ml() * gel_volume(c.domain) / 1e12);
}

// Counts that come from several values at once; each problem names the value to change.
void check_resource_limits(Reader& in, const YAML::Node& root, const RunConfig& c) {
  const YAML::Node run = child_of(root, "run");
  const double elements = double(element_count(c.domain));
  if (elements > double(protocol::kMaxElements))
    in.fail(c.domain.mesh_file.empty() ? "domain.divisions" : "domain.mesh",
            child_of(child_of(root, "domain"), c.domain.mesh_file.empty() ? "divisions" : "mesh"),
            count_text(elements) + " elements, over the limit of " + count_text(double(protocol::kMaxElements)) +
                " (memory estimate: " +
                protocol::describe(protocol::estimate_memory(node_count(c.domain), element_count(c.domain), 0)) + ")");
  const double steps = step_count(c.run);
  const bool fixed = c.run.time_steps == "fixed";
  if (steps > double(protocol::kMaxGrowthSteps)) {
    const char* key = fixed ? "dt" : "end_time";
    in.fail(std::string("run.") + key, child_of(run, key),
            (fixed ? format_double(c.run.dt) + " days gives " : std::string("gives at least ")) + count_text(steps) +
                " steps to run.end_time " + format_double(c.run.end_time) + " days, over the limit of " +
                count_text(double(protocol::kMaxGrowthSteps)));
  } else if (steps * c.coupling.solves_per_step() > double(protocol::kMaxSolves)) {
    in.fail("coupling.solves_per_step", child_of(child_of(root, "coupling"), "solves_per_step"),
            count_text(steps * c.coupling.solves_per_step()) + " solves over " + count_text(steps) +
                " steps, over the limit of " + count_text(double(protocol::kMaxSolves)));
  }
  const auto& spec = protocol::parameter_spec(*v1::GrowthConfig::descriptor()->FindFieldByName("fragment_count"));
  if (c.growth.fragment_count() == 0 && seeded_fragments(c) > spec.max())
    in.fail("growth.seeding_density_per_ml", child_of(child_of(root, "growth"), "seeding_density_per_ml"),
            "seeds " + count_text(seeded_fragments(c)) + " fragments in the gel, over the limit of " +
                count_text(spec.max()) + " (the range of growth.fragment_count)");
}

// The protocol sections are validated by their ParameterSpecs and rules (protocol/parameters.hpp);
// only run-level rules are written here.
void check_consistency(Reader& in, const YAML::Node& root, const RunConfig& c) {
  in.report(protocol::validate_parameters(c.density_scale, "density_scale"));
  in.report(protocol::validate_parameters(c.growth, "growth"));
  in.report(protocol::validate_parameters(c.mechanics, "mechanics"));
  in.report(protocol::validate_parameters(c.coupling, "coupling"));
  if (auto declared = protocol::builtin_backend_properties(c.mechanics.backend()))
    in.report(protocol::read_backend_properties(c.mechanics.backend_properties(), *declared,
                                                "mechanics.backend_properties"));
  if (c.run.time_steps == "fixed" && c.run.dt > c.run.end_time)
    in.fail("run.dt", child_of(child_of(root, "run"), "dt"), "must not exceed run.end_time");
  // Counts from several values mean something only once each value is valid on its own.
  if (in.problems().empty()) check_resource_limits(in, root, c);
}

// --- emitting --------------------------------------------------------------------------------

// `extra` adds keys that are not protocol fields (launch) before the map closes.
void emit_message(YAML::Emitter& out, const pb::Message& message, const std::string& path,
                  const std::function<void()>& extra = {}) {
  const pb::Descriptor* d = message.GetDescriptor();
  const pb::Reflection* r = message.GetReflection();
  out << YAML::BeginMap;
  for (int i = 0; i < d->field_count(); ++i) {
    const pb::FieldDescriptor* f = d->field(i);
    const std::string p = path + "." + f->name();
    if (hidden(f)) continue;
    out << YAML::Key << f->name() << YAML::Value;
    if (is_backend_properties(f)) {
      out << YAML::BeginMap;
      for (int k = 0; k < r->FieldSize(message, f); ++k) {
        const auto& p = static_cast<const v1::BackendProperty&>(r->GetRepeatedMessage(message, f, k));
        out << YAML::Key << p.name() << YAML::Value << p.value();
      }
      out << YAML::EndMap;
      continue;
    }
    if (f->is_repeated()) {
      out << YAML::Flow << YAML::BeginSeq;
      for (int k = 0; k < r->FieldSize(message, f); ++k)
        out << format_double(r->GetRepeatedDouble(message, f, k));
      out << YAML::EndSeq;
      continue;
    }
    switch (f->cpp_type()) {
      case pb::FieldDescriptor::CPPTYPE_DOUBLE: out << format_double(r->GetDouble(message, f)); break;
      case pb::FieldDescriptor::CPPTYPE_UINT32: out << r->GetUInt32(message, f); break;
      case pb::FieldDescriptor::CPPTYPE_UINT64: out << r->GetUInt64(message, f); break;
      case pb::FieldDescriptor::CPPTYPE_BOOL: out << r->GetBool(message, f); break;
      case pb::FieldDescriptor::CPPTYPE_STRING:
        out << YAML::DoubleQuoted << r->GetString(message, f);
        break;
      case pb::FieldDescriptor::CPPTYPE_ENUM: out << lower(r->GetEnum(message, f)->name()); break;
      case pb::FieldDescriptor::CPPTYPE_MESSAGE: emit_message(out, r->GetMessage(message, f), p); break;
      default: out << YAML::Null;
    }
  }
  if (extra) extra();
  out << YAML::EndMap;
}

void emit_launch(YAML::Emitter& out, const LaunchConfig& l) {
  out << YAML::Key << "launch" << YAML::Value << YAML::BeginMap;
  if (l.connect()) {
    out << YAML::Key << "endpoint" << YAML::Value << YAML::DoubleQuoted << l.endpoint;
    if (!l.curve_server_public_key_file.empty()) {  // the files, never the keys
      out << YAML::Key << "curve" << YAML::Value << YAML::BeginMap;
      out << YAML::Key << "server_public_key" << YAML::Value << YAML::DoubleQuoted << l.curve_server_public_key_file;
      if (!l.curve_client_secret_key_file.empty())
        out << YAML::Key << "client_secret_key" << YAML::Value << YAML::DoubleQuoted << l.curve_client_secret_key_file;
      out << YAML::EndMap;
    }
  } else {
    out << YAML::Key << "command" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (const auto& a : l.command) out << YAML::DoubleQuoted << a;
    out << YAML::EndSeq;
    if (!l.bind.empty()) out << YAML::Key << "bind" << YAML::Value << YAML::DoubleQuoted << l.bind;
    out << YAML::Key << "start_timeout" << YAML::Value << format_double(l.start_timeout);
    out << YAML::Key << "heartbeat_interval" << YAML::Value << format_double(l.heartbeat_interval);
  }
  out << YAML::Key << "silence_timeout" << YAML::Value << format_double(l.silence_timeout);
  out << YAML::Key << "call_timeout" << YAML::Value << format_double(l.call_timeout);
  out << YAML::EndMap;
}

const char* kind_name(v1::BoundaryKind k) {
  switch (k) {
    case v1::FREE: return "free";
    case v1::SYMMETRY: return "symmetry";
    case v1::FIXED: return "fixed";
    case v1::DISPLACED: return "displaced";
    default: return "unspecified";
  }
}

// A face's kind as the config writes it: a word, or {displacement: [ux, uy, uz]}.
void emit_face_kind(YAML::Emitter& out, const DomainSection& d, const std::string& face) {
  const v1::BoundaryKind kind = d.faces.at(face);
  if (kind != v1::DISPLACED) {
    out << kind_name(kind);
    return;
  }
  out << YAML::Flow << YAML::BeginMap << YAML::Key << "displacement" << YAML::Value << YAML::BeginSeq;
  for (double v : d.displacement.at(face)) out << format_double(v);
  out << YAML::EndSeq << YAML::EndMap;
}

// The domain as the user gave it (the resolved config): the box's size and divisions or the
// mesh file, and the boundary preset or map.
void emit_domain_as_given(YAML::Emitter& out, const DomainSection& d) {
  out << YAML::BeginMap;
  if (d.mesh_file.empty()) {
    out << YAML::Key << "size" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (double s : d.size) out << format_double(s);
    out << YAML::EndSeq;
    out << YAML::Key << "divisions" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (int n : d.divisions) out << n;
    out << YAML::EndSeq;
  } else {
    out << YAML::Key << "mesh" << YAML::Value << YAML::DoubleQuoted << d.mesh_file;
  }
  out << YAML::Key << "boundary" << YAML::Value;
  if (d.boundary != "explicit") {
    out << d.boundary;
  } else {
    out << YAML::BeginMap;
    for (const auto& face : d.mesh_file.empty() ? kFaceNames : face_set_names(d)) {
      out << YAML::Key << face << YAML::Value;
      emit_face_kind(out, d, face);
    }
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
}

// The domain as the physics sees it: the mesh by its content (counts and digest of the Mesh
// message) and every face set's kind, so the built-in box and a file holding the same box are
// the same physics (and the same run id).
void emit_domain_physics(YAML::Emitter& out, const DomainSection& d) {
  out << YAML::BeginMap;
  out << YAML::Key << "mesh" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "nodes" << YAML::Value << node_count(d);
  out << YAML::Key << "elements" << YAML::Value << element_count(d);
  out << YAML::Key << "digest" << YAML::Value << d.mesh_digest << YAML::EndMap;
  out << YAML::Key << "boundary" << YAML::Value << YAML::BeginMap;
  for (const auto& [face, kind] : d.faces) {
    out << YAML::Key << face << YAML::Value;
    emit_face_kind(out, d, face);
  }
  out << YAML::EndMap << YAML::EndMap;
}

void emit_probe_point(YAML::Emitter& out, const geometry::ProbePoint& p) {
  if (!p.set.empty()) {
    out << p.set;
    return;
  }
  out << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < 3; ++i) out << format_double(p.position(i));
  out << YAML::EndSeq;
}

// Every probe as load_config reads it back (the box's defaults written out too).
void emit_probes(YAML::Emitter& out, const std::vector<geometry::ProbeSpec>& probes) {
  out << YAML::Key << "probes" << YAML::Value << YAML::BeginMap;
  for (const auto& p : probes) {
    out << YAML::Key << p.name << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << geometry::probe_kind_name(p.kind) << YAML::Value;
    if (p.kind == geometry::ProbeKind::Displacement) {
      emit_probe_point(out, p.a);
    } else {
      out << YAML::BeginSeq;
      emit_probe_point(out, p.a);
      emit_probe_point(out, p.b);
      out << YAML::EndSeq;
    }
    if (p.direction) {
      out << YAML::Key << "direction" << YAML::Value << YAML::BeginSeq;
      for (int i = 0; i < 3; ++i) out << format_double((*p.direction)(i));
      out << YAML::EndSeq;
    }
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
}

void emit_run_and_domain(YAML::Emitter& out, const RunConfig& c, bool with_output) {
  out << YAML::Key << "run" << YAML::Value << YAML::BeginMap;
  if (with_output)
    out << YAML::Key << "output_dir" << YAML::Value << YAML::DoubleQuoted << c.run.output_dir;
  out << YAML::Key << "seed" << YAML::Value << c.run.seed;
  out << YAML::Key << "end_time" << YAML::Value << format_double(c.run.end_time);
  out << YAML::Key << "time_steps" << YAML::Value << c.run.time_steps;
  out << YAML::Key << "dt" << YAML::Value << format_double(c.run.dt);
  if (with_output) {
    out << YAML::Key << "output_interval" << YAML::Value << c.run.output_interval;
    out << YAML::Key << "checkpoint_interval" << YAML::Value << c.run.checkpoint_interval;
    out << YAML::Key << "trace" << YAML::Value << c.run.trace;
  }
  out << YAML::EndMap;
  out << YAML::Key << "domain" << YAML::Value;
  if (with_output) emit_domain_as_given(out, c.domain);
  else emit_domain_physics(out, c.domain);
  emit_probes(out, c.probes);  // in the run id too: they decide what summary.json holds
}

std::string emit(const RunConfig& c, bool full) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  emit_run_and_domain(out, c, full);
  if (full && c.fidelity) emit_fidelity(out, c);
  out << YAML::Key << "density_scale" << YAML::Value;
  emit_message(out, c.density_scale, "density_scale");
  out << YAML::Key << "coupling" << YAML::Value;
  emit_message(out, c.coupling, "coupling");
  out << YAML::Key << "growth" << YAML::Value;
  emit_message(out, c.growth, "growth", [&] {
    if (full) emit_launch(out, c.growth_launch);
  });
  out << YAML::Key << "mechanics" << YAML::Value;
  emit_message(out, c.mechanics, "mechanics", [&] {
    if (full) emit_launch(out, c.mechanics_launch);
  });
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace

ConfigError::ConfigError(std::vector<std::string> problems)
    : std::runtime_error(problems.empty() ? "invalid configuration" : problems.front()),
      problems_(std::move(problems)) {}

std::map<std::string, v1::BoundaryKind> boundary_preset(const std::string& name) {
  std::map<std::string, v1::BoundaryKind> faces{
      {"x_min", v1::FREE},     {"y_min", v1::FREE},     {"z_min", v1::FREE},
      {"x_max", v1::SYMMETRY}, {"y_max", v1::SYMMETRY}, {"z_max", v1::SYMMETRY}};
  if (name == "LAC") faces["x_min"] = v1::FIXED;
  else if (name == "SAC") faces["y_min"] = v1::FIXED;
  else if (name != "UNC") throw std::invalid_argument("unknown boundary preset '" + name + "'");
  return faces;
}

std::string parameter_reference() {
  return protocol::parameter_reference_markdown({
      {"density_scale", v1::DensityScale::descriptor(),
       "the collagen-density factor s_ρ, one section shared by growth and mechanics"},
      {"growth", v1::GrowthConfig::descriptor(), "the growth model (angio-growth)"},
      {"coupling", v1::CouplingSettings::descriptor(), "how angio-run couples the two services"},
      {"mechanics", v1::MechanicsConfig::descriptor(), "the matrix mechanics (angio-mechanics)"},
      {"mechanics.backend_properties", v1::FiniteStrainProperties::descriptor(),
       "engine knobs of the built-in finite_strain and small_strain backends (none has none)"},
  });
}

std::vector<double> step_times(const RunSection& run) {
  return run.time_steps == "fixed" ? model::fixed_step_times(run.dt, run.end_time)
                                   : model::published_step_times(run.end_time);
}

RunConfig load_config(const std::string& path, const LoadOptions& options) {
  std::ifstream file(path);
  if (!file) throw ConfigError({path + ": cannot open the config file"});
  std::stringstream text;
  text << file.rdbuf();

  YamlDocument document = read_single_document(text.str(), path);
  if (!document.problems.empty()) throw ConfigError(document.problems);
  YAML::Node root = document.root;

  std::vector<std::string> override_problems;
  std::set<std::string> overridden;
  if (root.IsMap())
    for (const auto& o : options.overrides) apply_override(root, o, overridden, override_problems);
  if (!override_problems.empty()) throw ConfigError(override_problems);
  drop_box_for_overridden_mesh(root, overridden);

  Reader in(path, overridden);
  RunConfig c;
  c.source_path = path;
  c.density_scale = protocol::default_density_scale();
  c.growth = protocol::default_growth_config();
  c.mechanics = protocol::default_mechanics_config();
  c.run.output_dir = "runs/" + fs::path(path).stem().string();
  c.coupling = protocol::with_defaults<v1::CouplingSettings>();
  if (in.check_keys(root, "", {"run", "domain", "probes", "density_scale", "coupling", "growth", "mechanics", "fidelity"})) {
    c.fidelity = read_fidelity(in, root, path, c.fidelity_table_file);
    read_run(in, root["run"], c.run);
    read_domain(in, root["domain"], c.domain, path);
    read_probes(in, root["probes"], c.probes);
    if (present(root["density_scale"]))
      in.read_message(root["density_scale"], "density_scale", &c.density_scale);
    if (present(root["coupling"])) in.read_message(root["coupling"], "coupling", &c.coupling);
    read_service(in, root["growth"], "growth", &c.growth, c.growth_launch, options, path);
    read_service(in, root["mechanics"], "mechanics", &c.mechanics, c.mechanics_launch, options,
                 path);
    check_consistency(in, root, c);
  }
  if (!in.problems().empty()) throw ConfigError(in.problems());

  complete_domain(c.domain);
  check_symmetry_planes_meet_at_right_angles(in, child_of(child_of(root, "domain"), "boundary"), c.domain);
  check_probes(in, root, c);
  if (!in.problems().empty()) throw ConfigError(in.problems());
  *c.growth.mutable_density_scale() = c.density_scale;
  *c.mechanics.mutable_active_stress()->mutable_density_scale() = c.density_scale;
  return c;
}

std::string memory_estimate(const RunConfig& config) {
  const auto estimate = protocol::estimate_memory(node_count(config.domain), element_count(config.domain),
                                                  static_cast<std::uint64_t>(seeded_fragments(config)));
  return std::to_string(element_count(config.domain)) + " elements, " + count_text(seeded_fragments(config)) +
         " fragments: " + protocol::describe(estimate);
}

std::string resolved_yaml(const RunConfig& config) { return emit(config, true); }
std::string physics_yaml(const RunConfig& config) { return emit(config, false); }

std::string make_run_id(const RunConfig& config) { return hex16(checkpoint::fnv1a64(physics_yaml(config))); }

}  // namespace angio::orchestrator
