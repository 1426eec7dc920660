#pragma once
// ParaView output in the VTK XML formats: UnstructuredGrid (.vtu) for the gel mesh, PolyData
// (.vtp) for the vessel network, and a Collection (.pvd) that lists the frames with their times.
// Arrays are inline base64 "binary", zlib-compressed (vtkZLibDataCompressor, read by every VTK XML
// reader: ParaView, VisIt, meshio, VTK's own): each array is a UInt64 header [number of blocks,
// block size, size of the last partial block (0: full), compressed size of each block], base64
// on its own, followed by the compressed blocks, base64. Float64 on the mesh, Float32 on the
// vessel network (its files are the largest of a run), Int32 connectivity. Each file also carries
// its time as the FieldData array "TimeValue".
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace angio::orchestrator {

struct VtkArray {
  std::string name;
  int components = 1;
  std::vector<double> values;  // tuple-major: components values per point or cell
};

// Hex8 mesh in the reference configuration (points 3 per node, connectivity 8 per element in
// VTK_HEXAHEDRON order); `displacement` etc. go in point_data. Throws std::invalid_argument when
// an array's size does not match, std::runtime_error on I/O failure.
void write_vtu(const std::string& path, double time, const std::vector<double>& points,
               const std::vector<std::uint32_t>& hex_connectivity,
               const std::vector<VtkArray>& point_data, const std::vector<VtkArray>& cell_data);

// Line segments (2 point ids each) as VTK lines; cell_data is per segment.
void write_vtp(const std::string& path, double time, const std::vector<double>& points,
               const std::vector<std::uint32_t>& segments, const std::vector<VtkArray>& point_data,
               const std::vector<VtkArray>& cell_data);

// A time series: add() a frame, write() rewrites the whole .pvd (after every frame, so a run that
// stops early still leaves a readable series). File names are stored relative to the .pvd.
class PvdCollection {
 public:
  explicit PvdCollection(std::string path) : path_(std::move(path)) {}
  void add(double time, const std::string& relative_file);
  void write() const;
  std::size_t size() const { return frames_.size(); }

 private:
  std::string path_;
  std::vector<std::pair<double, std::string>> frames_;
};

std::string base64_encode(const unsigned char* data, std::size_t size);

// The uncompressed bytes of one zlib-compressed inline array (the layout above), from its base64
// text; throws std::runtime_error naming `what` when the text is not such an array.
std::string decode_compressed_block(const std::string& base64_text, const std::string& what);

}  // namespace angio::orchestrator
