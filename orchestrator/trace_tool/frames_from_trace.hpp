#pragma once
// `angio-trace frames`: the output frames rebuilt from a trace alone (a full trace) or from a
// trace and its run directory's vessel frames (a slim trace: each NetworkReference is resolved
// against the file it names, counts and digest checked). The frames are written by the same
// FrameWriter as in a run, with the same choice of replies as FrameObserver: the GrowthReply
// that carries the network and the last MechanicsReply of that step (or of an earlier one).
// So a rebuilt frame equals the written one byte for byte when the trace is faithful.
#include <string>

#include "protocol/trace.hpp"

namespace angio::trace_tool {

// Writes mesh_NNNN.vtu / vessels_NNNN.vtp and the .pvd files into out_dir (created); run_dir
// holds the frames a slim trace refers to. Returns the number of frames. Throws
// std::runtime_error for a trace without the growth Init or a reference that does not resolve.
std::size_t rebuild_frames(const protocol::Trace& trace, const std::string& run_dir, const std::string& out_dir);

}  // namespace angio::trace_tool
