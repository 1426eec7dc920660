#include "orchestrator/output/vessel_frame.hpp"
#include "orchestrator/output/vtk_writer.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace angio::orchestrator {
namespace {

struct RawArray {
  std::string type;
  std::string bytes;  // the values, without the UInt64 size header
};

std::string attribute(const std::string& tag, const std::string& name) {
  const std::string key = name + "=\"";
  const auto at = tag.find(key);
  if (at == std::string::npos) return {};
  const auto end = tag.find('"', at + key.size());
  return tag.substr(at + key.size(), end - at - key.size());
}

// Every binary DataArray of the file by name (write_vtp's layout: one base64 block each, zlib
// compressed when the file names vtkZLibDataCompressor, with a UInt64 byte count otherwise).
std::map<std::string, RawArray> data_arrays(const std::string& path, const std::string& text) {
  std::map<std::string, RawArray> arrays;
  const auto root = text.find("<VTKFile");
  const bool compressed = root != std::string::npos &&
                          attribute(text.substr(root, text.find('>', root) - root), "compressor") == "vtkZLibDataCompressor";
  for (std::size_t at = text.find("<DataArray"); at != std::string::npos; at = text.find("<DataArray", at + 1)) {
    const auto tag_end = text.find('>', at);
    const std::string tag = text.substr(at, tag_end - at);
    if (attribute(tag, "format") != "binary") continue;
    const auto close = text.find("</DataArray>", tag_end);
    std::string b64;
    for (std::size_t i = tag_end + 1; i < close; ++i)
      if (!std::isspace(static_cast<unsigned char>(text[i]))) b64 += text[i];
    if (compressed) {
      arrays[attribute(tag, "Name")] = {attribute(tag, "type"),
                                        decode_compressed_block(b64, path + ": array " + attribute(tag, "Name"))};
      continue;
    }
    std::string raw = base64_decode(b64);
    std::uint64_t size = 0;
    if (raw.size() < sizeof size) throw std::runtime_error(path + ": truncated array " + attribute(tag, "Name"));
    std::memcpy(&size, raw.data(), sizeof size);
    if (raw.size() < sizeof size + size) throw std::runtime_error(path + ": truncated array " + attribute(tag, "Name"));
    arrays[attribute(tag, "Name")] = {attribute(tag, "type"), raw.substr(sizeof size, size)};
  }
  return arrays;
}

// An array the writer leaves out when the reply did not have it is optional here too.
template <typename T>
std::vector<T> values(const std::map<std::string, RawArray>& arrays, const std::string& path, const std::string& name,
                      const char* type, bool optional = false) {
  const auto it = arrays.find(name);
  if (it == arrays.end() && optional) return {};
  if (it == arrays.end()) throw std::runtime_error(path + ": no array '" + name + "'");
  if (it->second.type != type) throw std::runtime_error(path + ": array '" + name + "' is not " + type);
  std::vector<T> v(it->second.bytes.size() / sizeof(T));
  if (!v.empty()) std::memcpy(v.data(), it->second.bytes.data(), v.size() * sizeof(T));
  return v;
}

}  // namespace

std::string base64_decode(const std::string& text) {
  auto digit = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::string out;
  out.reserve(text.size() / 4 * 3);
  unsigned v = 0;
  int bits = 0;
  for (char c : text) {
    if (c == '=') break;
    const int d = digit(c);
    if (d < 0) throw std::runtime_error("base64: invalid character");
    v = (v << 6) | unsigned(d);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(char((v >> bits) & 0xff));
    }
  }
  return out;
}

std::string vessel_frame_file(std::size_t index) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "frames/vessels_%04zu.vtp", index);
  return buffer;
}

v1::VesselNetwork read_vessel_frame(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::stringstream text;
  text << in.rdbuf();
  const auto arrays = data_arrays(path, text.str());
  v1::VesselNetwork net;
  for (float x : values<float>(arrays, path, "Points", "Float32")) net.add_points(x);
  const auto connectivity = values<std::int32_t>(arrays, path, "connectivity", "Int32");
  const auto offsets = values<std::int32_t>(arrays, path, "offsets", "Int32");
  for (std::size_t c = 0; c < offsets.size(); ++c)
    if (offsets[c] != std::int32_t(2 * (c + 1))) throw std::runtime_error(path + ": a line is not one segment");
  for (std::int32_t id : connectivity) net.add_segments(std::uint32_t(id));
  for (float id : values<float>(arrays, path, "vessel_id", "Float32", true)) net.add_vessel_id(std::uint32_t(id));
  for (float a : values<float>(arrays, path, "age", "Float32", true)) net.add_age(a);
  for (float a : values<float>(arrays, path, "angle_to_x_deg", "Float32", true)) net.add_angle_to_x_deg(a);
  return net;
}

}  // namespace angio::orchestrator
