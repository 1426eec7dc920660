#pragma once
// Reads a vessels_NNNN.vtp frame written by write_vtp back into the VesselNetwork it was written
// from: float32 points, the lines' point pairs and the per-segment arrays. That is what a slim
// trace relies on (protocol/network_reference.hpp): the frame holds the reply's exact values
// (vessel ids are stored as Float32, exact below 2^24).
// Throws std::runtime_error naming the file when it cannot be read or lacks an array.
#include <string>

#include "protocol/envelope.hpp"

namespace angio::orchestrator {

namespace v1 = ::angiocosim::v1;

v1::VesselNetwork read_vessel_frame(const std::string& path);

// The frame file a reply's network goes to: frames/vessels_NNNN.vtp, relative to the run directory.
std::string vessel_frame_file(std::size_t index);

std::string base64_decode(const std::string& text);

}  // namespace angio::orchestrator
