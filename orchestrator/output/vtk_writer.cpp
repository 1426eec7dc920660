#include "orchestrator/output/vtk_writer.hpp"

#include "orchestrator/output/atomic_file.hpp"
#include "orchestrator/output/vessel_frame.hpp"

#include <zlib.h>

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace angio::orchestrator {
namespace {

std::string number(double v) {
  char buffer[64];
  auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, r.ptr);
}

// VTK's own block size; zlib's fastest level: the vessel frames of a LAC run shrink about 2× at
// ~100 MB/s, so a 20 MB frame costs ~0.2 s (level 6 gains a few % for 5× the time).
constexpr std::uint64_t kBlockBytes = 32768;
constexpr int kZlibLevel = Z_BEST_SPEED;

// One inline compressed array: base64(header) + base64(compressed blocks), as described in the
// header file.
template <typename T>
std::string binary_block(const std::vector<T>& values) {
  const std::uint64_t bytes = values.size() * sizeof(T);
  const auto* raw = reinterpret_cast<const unsigned char*>(values.data());
  const std::uint64_t blocks = (bytes + kBlockBytes - 1) / kBlockBytes;
  std::vector<std::uint64_t> header{blocks, kBlockBytes, bytes % kBlockBytes};
  std::vector<unsigned char> packed;
  for (std::uint64_t b = 0; b < blocks; ++b) {
    const uLong in = uLong(std::min(kBlockBytes, bytes - b * kBlockBytes));
    uLongf out = compressBound(in);
    const std::size_t at = packed.size();
    packed.resize(at + out);
    if (compress2(packed.data() + at, &out, raw + b * kBlockBytes, in, kZlibLevel) != Z_OK)
      throw std::runtime_error("VTK output: zlib could not compress a block");
    packed.resize(at + out);
    header.push_back(out);
  }
  return base64_encode(reinterpret_cast<const unsigned char*>(header.data()), header.size() * sizeof(std::uint64_t)) +
         base64_encode(packed.data(), packed.size());
}

template <typename T>
void data_array(std::ostream& out, const char* type, const std::string& name, int components,
                const std::vector<T>& values) {
  out << "        <DataArray type=\"" << type << "\" Name=\"" << name
      << "\" NumberOfComponents=\"" << components << "\" format=\"binary\">\n          "
      << binary_block(values) << "\n        </DataArray>\n";
}

void check_arrays(const std::vector<VtkArray>& arrays, std::size_t count, const char* what) {
  for (const auto& a : arrays) {
    if (a.components < 1 || a.values.size() != count * static_cast<std::size_t>(a.components))
      throw std::invalid_argument("VTK array '" + a.name + "' has " +
                                  std::to_string(a.values.size()) + " values for " +
                                  std::to_string(count) + " " + what + " × " +
                                  std::to_string(a.components));
  }
}

// Float32 is enough for the vessel network (µm positions in a 10⁴ µm gel keep ~1e-3 µm) and
// halves the largest files of a run; the mesh keeps Float64.
void attribute_data(std::ostream& out, const char* tag, const std::vector<VtkArray>& arrays,
                    bool single_precision = false) {
  out << "      <" << tag << ">\n";
  for (const auto& a : arrays) {
    if (single_precision)
      data_array(out, "Float32", a.name, a.components, std::vector<float>(a.values.begin(), a.values.end()));
    else
      data_array(out, "Float64", a.name, a.components, a.values);
  }
  out << "      </" << tag << ">\n";
}

void time_field(std::ostream& out, double time) {
  out << "    <FieldData>\n      <DataArray type=\"Float64\" Name=\"TimeValue\" "
         "NumberOfTuples=\"1\" format=\"ascii\">"
      << number(time) << "</DataArray>\n    </FieldData>\n";
}

const char* kHeader =
    "<?xml version=\"1.0\"?>\n"
    "<VTKFile type=\"%s\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\" "
    "compressor=\"vtkZLibDataCompressor\">\n";

std::string header(const char* type) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, kHeader, type);
  return buffer;
}

}  // namespace

std::string base64_encode(const unsigned char* data, std::size_t size) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < size; i += 3) {
    const unsigned v = (data[i] << 16) | (data[i + 1] << 8) | data[i + 2];
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += table[(v >> 6) & 63];
    out += table[v & 63];
  }
  if (i < size) {
    unsigned v = data[i] << 16;
    if (i + 1 < size) v |= data[i + 1] << 8;
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += i + 1 < size ? table[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string decode_compressed_block(const std::string& text, const std::string& what) {
  auto fail = [&](const char* why) { return std::runtime_error(what + ": " + why); };
  constexpr std::size_t kFixed = 3 * sizeof(std::uint64_t);  // 24 bytes = 32 base64 characters
  if (text.size() < 32) throw fail("truncated compressed array");
  std::uint64_t fixed[3];
  std::memcpy(fixed, base64_decode(text.substr(0, 32)).data(), kFixed);
  const std::uint64_t blocks = fixed[0], block = fixed[1], last = fixed[2];
  if (blocks > (1u << 26) || (blocks && (block == 0 || block > (1u << 30))) || last > block)
    throw fail("implausible compression header");
  const std::size_t header_bytes = kFixed + blocks * sizeof(std::uint64_t);
  const std::size_t header_chars = (header_bytes + 2) / 3 * 4;
  if (text.size() < header_chars) throw fail("truncated compression header");
  const std::string header = base64_decode(text.substr(0, header_chars));
  const std::string packed = base64_decode(text.substr(header_chars));
  std::vector<std::uint64_t> sizes(blocks);  // compressed size of each block
  if (blocks) std::memcpy(sizes.data(), header.data() + kFixed, blocks * sizeof(std::uint64_t));
  std::uint64_t total = 0;
  for (std::uint64_t c : sizes) total += c;
  if (total != packed.size()) throw fail("the compressed sizes do not add up to the data");
  std::string out;
  std::size_t at = 0;
  for (std::uint64_t b = 0; b < blocks; ++b) {
    const std::uint64_t csize = sizes[b];
    uLongf size = uLongf(b + 1 == blocks && last ? last : block);
    const std::size_t start = out.size();
    out.resize(start + size);
    if (uncompress(reinterpret_cast<Bytef*>(out.data() + start), &size,
                   reinterpret_cast<const Bytef*>(packed.data() + at), uLong(csize)) != Z_OK)
      throw fail("a block does not decompress");
    out.resize(start + size);
    at += csize;
  }
  return out;
}

void write_vtu(const std::string& path, double time, const std::vector<double>& points,
               const std::vector<std::uint32_t>& hex_connectivity,
               const std::vector<VtkArray>& point_data, const std::vector<VtkArray>& cell_data) {
  if (points.size() % 3 != 0 || hex_connectivity.size() % 8 != 0)
    throw std::invalid_argument("write_vtu: points need 3 values, cells 8 node ids");
  const std::size_t n_points = points.size() / 3;
  const std::size_t n_cells = hex_connectivity.size() / 8;
  check_arrays(point_data, n_points, "points");
  check_arrays(cell_data, n_cells, "cells");
  std::vector<std::int32_t> connectivity(hex_connectivity.begin(), hex_connectivity.end());
  std::vector<std::int32_t> offsets(n_cells);
  for (std::size_t c = 0; c < n_cells; ++c) offsets[c] = static_cast<std::int32_t>(8 * (c + 1));
  const std::vector<std::uint8_t> types(n_cells, 12);  // VTK_HEXAHEDRON

  std::ostringstream out;
  out << header("UnstructuredGrid") << "  <UnstructuredGrid>\n";
  time_field(out, time);
  out << "    <Piece NumberOfPoints=\"" << n_points << "\" NumberOfCells=\"" << n_cells << "\">\n";
  attribute_data(out, "PointData", point_data);
  attribute_data(out, "CellData", cell_data);
  out << "      <Points>\n";
  data_array(out, "Float64", "Points", 3, points);
  out << "      </Points>\n      <Cells>\n";
  data_array(out, "Int32", "connectivity", 1, connectivity);
  data_array(out, "Int32", "offsets", 1, offsets);
  data_array(out, "UInt8", "types", 1, types);
  out << "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
  write_file_atomically(path, out.str());
}

void write_vtp(const std::string& path, double time, const std::vector<double>& points,
               const std::vector<std::uint32_t>& segments, const std::vector<VtkArray>& point_data,
               const std::vector<VtkArray>& cell_data) {
  if (points.size() % 3 != 0 || segments.size() % 2 != 0)
    throw std::invalid_argument("write_vtp: points need 3 values, segments 2 point ids");
  const std::size_t n_points = points.size() / 3;
  const std::size_t n_lines = segments.size() / 2;
  for (std::uint32_t id : segments)
    if (id >= n_points) throw std::invalid_argument("write_vtp: segment point id out of range");
  check_arrays(point_data, n_points, "points");
  check_arrays(cell_data, n_lines, "segments");
  if (2 * n_lines > static_cast<std::size_t>(INT32_MAX))
    throw std::invalid_argument("write_vtp: too many segments for Int32 offsets");
  std::vector<std::int32_t> connectivity(segments.begin(), segments.end());
  std::vector<std::int32_t> offsets(n_lines);
  for (std::size_t c = 0; c < n_lines; ++c) offsets[c] = static_cast<std::int32_t>(2 * (c + 1));

  std::ostringstream out;
  out << header("PolyData") << "  <PolyData>\n";
  time_field(out, time);
  out << "    <Piece NumberOfPoints=\"" << n_points << "\" NumberOfVerts=\"0\" NumberOfLines=\""
      << n_lines << "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n";
  attribute_data(out, "PointData", point_data, true);
  attribute_data(out, "CellData", cell_data, true);
  out << "      <Points>\n";
  data_array(out, "Float32", "Points", 3, std::vector<float>(points.begin(), points.end()));
  out << "      </Points>\n      <Lines>\n";
  data_array(out, "Int32", "connectivity", 1, connectivity);
  data_array(out, "Int32", "offsets", 1, offsets);
  out << "      </Lines>\n    </Piece>\n  </PolyData>\n</VTKFile>\n";
  write_file_atomically(path, out.str());
}

void PvdCollection::add(double time, const std::string& relative_file) {
  frames_.emplace_back(time, relative_file);
}

void PvdCollection::write() const {
  std::ostringstream out;
  out << "<?xml version=\"1.0\"?>\n"
         "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
         "  <Collection>\n";
  for (const auto& [time, file] : frames_)
    out << "    <DataSet timestep=\"" << number(time) << "\" group=\"\" part=\"0\" file=\"" << file
        << "\"/>\n";
  out << "  </Collection>\n</VTKFile>\n";
  write_file_atomically(path_, out.str());
}

}  // namespace angio::orchestrator
