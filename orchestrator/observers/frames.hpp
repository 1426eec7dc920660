#pragma once
// Output frames: turns the latest replies into mesh_NNNN.vtu and vessels_NNNN.vtp and keeps the
// two .pvd time series up to date. Frame 0 is the initial state (after the no-load solve).
// FrameObserver decides which steps get a frame; FrameWriter writes one.
//
// Mesh fields come from the last MechanicsReply (displacement, J per node and per element,
// active-stress magnitude) and the last GrowthReply (φ per element, ρ per node, fibril direction
// when included). Arrays a service did not send, or sent with the wrong size, are left out of
// the file rather than guessed. The vessel network is in the current configuration.
#include <future>
#include <string>

#include "geometry/hex_mesh.hpp"
#include "orchestrator/observers/run_observer.hpp"
#include "orchestrator/output/vtk_writer.hpp"
#include "protocol/envelope.hpp"

namespace angio::orchestrator {

namespace v1 = ::angiocosim::v1;

class FrameWriter {
 public:
  // vessel_radius (µm, growth.vessel_radius) goes on every segment, for ParaView's Tube filter.
  // In the background (asynchronous = true), write() copies what the frame needs and returns;
  // compressing and writing the files, then the .pvd series, run on one worker thread while the
  // services compute the next steps. At most one frame is in flight: write() and finish() wait
  // for it first, and rethrow what it failed with, so a frame that could not be written fails
  // the run at the next frame or at its end (the run never looks finished without its frames).
  FrameWriter(std::string run_dir, const geometry::HexMesh& mesh, double vessel_radius, bool asynchronous = false);
  ~FrameWriter();  // waits for the frame in flight
  FrameWriter(const FrameWriter&) = delete;
  FrameWriter& operator=(const FrameWriter&) = delete;
  // Writes frame `index` at `time` and rewrites mesh.pvd / vessels.pvd.
  void write(double time, const v1::GrowthReply& growth, const v1::MechanicsReply& mechanics);
  // Waits until every frame is on disk; rethrows a background write's failure.
  void finish();
  std::size_t frames() const { return frames_; }  // written, or in flight
  // A resumed run: counts the frames 0 .. count-1 already on disk into the series (not rewritten),
  // deletes any later frame files, and rewrites mesh.pvd / vessels.pvd.
  void keep_frames(const std::vector<double>& times);
  // Where the next write() puts the vessel network, relative to the run directory.
  std::string next_vessel_file() const;

 private:
  struct Frame;  // one frame's files' content, copied out of the replies
  void write_files(const Frame& frame);
  std::string dir_;
  bool asynchronous_;
  std::size_t frames_ = 0;
  std::future<void> in_flight_;
  std::vector<double> points_;
  std::vector<std::uint32_t> cells_;
  std::size_t nodes_, elements_;
  double vessel_radius_;
  PvdCollection mesh_series_;
  PvdCollection vessel_series_;
};

// A frame at step 0, at every output_interval-th coupled step before the last, and at the final
// apply-only step, which stands for step N: its network has been moved by step N's solve, so it
// overlays the final mesh exactly. The mesh fields are those of the latest solve (on the final
// step, step N's).
class FrameObserver final : public RunObserver {
 public:
  FrameObserver(std::string run_dir, const geometry::HexMesh& mesh, double vessel_radius,
                std::uint32_t output_interval, std::uint32_t steps);
  bool needs_network(const Step& step) const override;
  void run_resumed(const RunStart& start, std::uint32_t checkpoint_step) override;
  void step_replayed(const StepResult& result) override;
  void step_completed(const StepResult& result, const StepTimings&) override;
  void run_finished(const RunOutcome&) override { writer_.finish(); }
  // Every frame so far on disk (a checkpoint calls it: what it resumes from must be there).
  void flush() { writer_.finish(); }
  std::size_t frames() const { return writer_.frames(); }
  const FrameWriter& writer() const { return writer_; }

 private:
  FrameWriter writer_;
  std::uint32_t output_interval_;
  std::uint32_t steps_;  // N
  v1::MechanicsReply latest_solve_;
};

}  // namespace angio::orchestrator
