#pragma once
// The vessel network as VTK XML PolyData (.vtp, ASCII): points, one line cell per segment, cell
// arrays (vessel_id, age, angle, ...) and the time as field data "TimeValue". Plain arrays in, so
// the orchestrator can write frames straight from a v1::VesselNetwork message.
// Throws std::invalid_argument for inconsistent sizes or ids, std::runtime_error when the file
// cannot be written.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace angio::growth {

struct NetworkArrays;  // growth_model.hpp

struct CellArray {
  std::string name;
  std::vector<double> values;  // one per segment
};

void write_vtp(const std::string& path, const std::vector<double>& points, const std::vector<std::uint32_t>& segments,
               const std::vector<CellArray>& cell_arrays, double time);
// The network of a GrowthModel (network_arrays()) with cell arrays vessel_id, age, angle_to_x_deg.
void write_network_vtp(const std::string& path, const NetworkArrays& network, double time);
std::string vtp_text(const std::vector<double>& points, const std::vector<std::uint32_t>& segments,
                     const std::vector<CellArray>& cell_arrays, double time);

}  // namespace angio::growth
