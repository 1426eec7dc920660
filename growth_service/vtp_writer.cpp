#include "growth_service/vtp_writer.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "growth_service/growth_model.hpp"

namespace angio::growth {

std::string vtp_text(const std::vector<double>& points, const std::vector<std::uint32_t>& segments,
                     const std::vector<CellArray>& cell_arrays, double time) {
  if (points.size() % 3) throw std::invalid_argument("write_vtp: points need 3 values each");
  if (segments.size() % 2) throw std::invalid_argument("write_vtp: segments need 2 point ids each");
  const std::size_t np = points.size() / 3, ns = segments.size() / 2;
  for (auto id : segments)
    if (id >= np) throw std::invalid_argument("write_vtp: segment refers to a missing point");
  for (const auto& a : cell_arrays)
    if (a.values.size() != ns) throw std::invalid_argument("write_vtp: cell array '" + a.name + "' needs one value per segment");
  std::ostringstream s;
  s.precision(17);  // round-trips doubles exactly
  s << "<?xml version=\"1.0\"?>\n"
    << "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\">\n<PolyData>\n"
    << "<FieldData>\n<DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">"
    << time << "</DataArray>\n</FieldData>\n"
    << "<Piece NumberOfPoints=\"" << np << "\" NumberOfVerts=\"0\" NumberOfLines=\"" << ns
    << "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n"
    << "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < points.size(); ++i) s << points[i] << ((i % 3 == 2) ? '\n' : ' ');
  s << "</DataArray>\n</Points>\n<Lines>\n<DataArray type=\"UInt32\" Name=\"connectivity\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < segments.size(); ++i) s << segments[i] << ((i % 2) ? '\n' : ' ');
  s << "</DataArray>\n<DataArray type=\"UInt64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < ns; ++i) s << 2 * (i + 1) << '\n';
  s << "</DataArray>\n</Lines>\n<CellData>\n";
  for (const auto& a : cell_arrays) {
    s << "<DataArray type=\"Float64\" Name=\"" << a.name << "\" format=\"ascii\">\n";
    for (double v : a.values) s << v << '\n';
    s << "</DataArray>\n";
  }
  s << "</CellData>\n</Piece>\n</PolyData>\n</VTKFile>\n";
  return s.str();
}

void write_vtp(const std::string& path, const std::vector<double>& points, const std::vector<std::uint32_t>& segments,
               const std::vector<CellArray>& cell_arrays, double time) {
  const std::string text = vtp_text(points, segments, cell_arrays, time);
  std::ofstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error("write_vtp: cannot open " + path);
  f << text;
  if (!f.flush()) throw std::runtime_error("write_vtp: cannot write " + path);
}

void write_network_vtp(const std::string& path, const NetworkArrays& n, double time) {
  std::vector<CellArray> cells{{"vessel_id", {n.vessel_id.begin(), n.vessel_id.end()}},
                               {"age", n.age},
                               {"angle_to_x_deg", n.angle_to_x_deg}};
  write_vtp(path, n.points, n.segments, cells, time);
}

}  // namespace angio::growth
