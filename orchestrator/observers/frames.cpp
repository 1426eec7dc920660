#include "orchestrator/observers/frames.hpp"

#include <cstdio>
#include <filesystem>
#include <memory>

#include "orchestrator/output/vessel_frame.hpp"

namespace angio::orchestrator {

namespace {

template <typename Field>
void add_if_sized(std::vector<VtkArray>& arrays, const char* name, int components,
                  const Field& field, std::size_t count) {
  if (field.size() == 0 || static_cast<std::size_t>(field.size()) != count * components) return;
  arrays.push_back({name, components, std::vector<double>(field.begin(), field.end())});
}

// Green–Lagrange strain E = ½(FᵀF − I) per node from the nodal F (row-major, 9 per node): the
// strain a user colours the gel by, from the same F the mesh output carries.
std::vector<double> green_lagrange_strain(const google::protobuf::RepeatedField<double>& f) {
  std::vector<double> e(f.size());
  for (int n = 0; n + 9 <= f.size(); n += 9)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        double c = 0;
        for (int k = 0; k < 3; ++k) c += f[n + 3 * k + i] * f[n + 3 * k + j];
        e[std::size_t(n + 3 * i + j)] = 0.5 * (c - (i == j ? 1.0 : 0.0));
      }
  return e;
}

std::string frame_name(const char* stem, std::size_t index, const char* ext) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%s_%04zu.%s", stem, index, ext);
  return buffer;
}

}  // namespace

struct FrameWriter::Frame {
  double time = 0;
  std::size_t index = 0;
  std::vector<VtkArray> point_data, cell_data, segment_data;
  std::vector<double> points;
  std::vector<std::uint32_t> segments;
};

FrameWriter::FrameWriter(std::string run_dir, const geometry::HexMesh& mesh, double vessel_radius, bool asynchronous)
    : dir_(std::move(run_dir)),
      asynchronous_(asynchronous),
      nodes_(mesh.node_count()),
      elements_(mesh.element_count()),
      vessel_radius_(vessel_radius),
      mesh_series_(dir_ + "/mesh.pvd"),
      vessel_series_(dir_ + "/vessels.pvd") {
  std::filesystem::create_directories(dir_ + "/frames");
  for (const auto& x : mesh.nodes) points_.insert(points_.end(), {x[0], x[1], x[2]});
  for (const auto& e : mesh.elements) cells_.insert(cells_.end(), e.begin(), e.end());
}

FrameWriter::~FrameWriter() {
  if (in_flight_.valid()) in_flight_.wait();  // a failure it had is the run's to report, not ours
}

void FrameWriter::finish() {
  if (in_flight_.valid()) in_flight_.get();
}

void FrameWriter::write(double time, const v1::GrowthReply& growth,
                        const v1::MechanicsReply& mechanics) {
  finish();
  auto frame = std::make_shared<Frame>();
  frame->time = time;
  frame->index = frames_++;
  const auto& k = mechanics.kinematics();
  auto& point_data = frame->point_data;
  auto& cell_data = frame->cell_data;
  add_if_sized(point_data, "displacement", 3, k.displacement(), nodes_);
  add_if_sized(point_data, "J", 1, k.jacobian(), nodes_);
  add_if_sized(point_data, "deformation_gradient", 9, k.deformation_gradient(), nodes_);
  add_if_sized(point_data, "green_lagrange_strain", 9, green_lagrange_strain(k.deformation_gradient()), nodes_);
  add_if_sized(point_data, "rho", 1, growth.density(), nodes_);
  add_if_sized(point_data, "fibril_direction", 3, growth.fibril_direction(), nodes_);
  add_if_sized(cell_data, "phi", 1, growth.phi(), elements_);
  add_if_sized(cell_data, "J", 1, mechanics.element_jacobian(), elements_);
  add_if_sized(cell_data, "active_stress_magnitude", 1, mechanics.active_stress_magnitude(),
               elements_);
  add_if_sized(cell_data, "cauchy_stress", 9, mechanics.element_cauchy_stress(), elements_);

  const auto& net = growth.network();
  frame->points.assign(net.points().begin(), net.points().end());  // float32 values, kept exact
  frame->segments.assign(net.segments().begin(), net.segments().end());
  const std::size_t n_segments = frame->segments.size() / 2;
  add_if_sized(frame->segment_data, "vessel_id", 1, net.vessel_id(), n_segments);
  add_if_sized(frame->segment_data, "age", 1, net.age(), n_segments);
  add_if_sized(frame->segment_data, "angle_to_x_deg", 1, net.angle_to_x_deg(), n_segments);
  add_if_sized(frame->segment_data, "radius", 1, std::vector<double>(n_segments, vessel_radius_), n_segments);
  if (asynchronous_)
    in_flight_ = std::async(std::launch::async, [this, frame] { write_files(*frame); });
  else
    write_files(*frame);
}

// The frame's two files, then the series that list them (so a .pvd never names a file that is
// not complete).
void FrameWriter::write_files(const Frame& frame) {
  const std::string mesh_file = "frames/" + frame_name("mesh", frame.index, "vtu");
  write_vtu(dir_ + "/" + mesh_file, frame.time, points_, cells_, frame.point_data, frame.cell_data);
  const std::string vessel_file = vessel_frame_file(frame.index);
  write_vtp(dir_ + "/" + vessel_file, frame.time, frame.points, frame.segments, {}, frame.segment_data);
  mesh_series_.add(frame.time, mesh_file);
  vessel_series_.add(frame.time, vessel_file);
  mesh_series_.write();
  vessel_series_.write();
}

void FrameWriter::keep_frames(const std::vector<double>& times) {
  finish();
  frames_ = times.size();
  for (std::size_t index = 0; index < times.size(); ++index) {
    mesh_series_.add(times[index], "frames/" + frame_name("mesh", index, "vtu"));
    vessel_series_.add(times[index], "frames/" + frame_name("vessels", index, "vtp"));
  }
  // What the interrupted run wrote after the checkpoint is not part of this run.
  std::error_code ec;
  for (std::size_t index = times.size();; ++index) {
    const bool mesh = std::filesystem::remove(dir_ + "/frames/" + frame_name("mesh", index, "vtu"), ec);
    const bool vessels = std::filesystem::remove(dir_ + "/frames/" + frame_name("vessels", index, "vtp"), ec);
    if (!mesh && !vessels) break;
  }
  mesh_series_.write();
  vessel_series_.write();
}

std::string FrameWriter::next_vessel_file() const { return vessel_frame_file(frames_); }

FrameObserver::FrameObserver(std::string run_dir, const geometry::HexMesh& mesh, double vessel_radius,
                             std::uint32_t output_interval, std::uint32_t steps)
    : writer_(std::move(run_dir), mesh, vessel_radius, true), output_interval_(output_interval), steps_(steps) {}

bool FrameObserver::needs_network(const Step& step) const {
  if (step.kind != StepKind::kCoupled) return true;
  return step.index < steps_ && step.index % output_interval_ == 0;
}

// The frames of steps 0 .. k are those needs_network() chose then: the same rule, replayed.
void FrameObserver::run_resumed(const RunStart& start, std::uint32_t checkpoint_step) {
  std::vector<double> times;
  for (std::uint32_t n = 0; n <= checkpoint_step; ++n) {
    const Step step{n == 0 ? StepKind::kInitial : StepKind::kCoupled, n, 0.0,
                    n == 0 ? 0.0 : start.step_times.at(n - 1)};
    if (needs_network(step)) times.push_back(step.time_end);
  }
  writer_.keep_frames(times);
}

void FrameObserver::step_replayed(const StepResult& result) {
  if (!result.solves.empty()) latest_solve_ = result.solves.back();
}

void FrameObserver::step_completed(const StepResult& result, const StepTimings&) {
  if (!result.solves.empty()) latest_solve_ = result.solves.back();
  if (needs_network(result.step)) writer_.write(result.step.time_end, result.growth, latest_solve_);
}

}  // namespace angio::orchestrator
