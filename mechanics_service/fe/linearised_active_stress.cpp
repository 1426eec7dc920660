#include "mechanics_service/fe/linearised_active_stress.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

namespace angio::mechanics {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The first-order model's value at a point moved by d from its expansion point.
Mat3 expanded(const StressSample& at, const Vec3& d) {
  return at.stress + at.gradient[0] * d(0) + at.gradient[1] * d(1) + at.gradient[2] * d(2);
}

// The points the error check evaluates: the expansion's error grows with the distance from its
// point, so half the sample is the points that moved farthest, the other half an even spread
// over the rest. A total order (distance, then index): the sample is deterministic.
std::vector<std::size_t> check_sample(const std::vector<Vec3>& x, const std::vector<Vec3>& anchors,
                                      std::size_t sample) {
  std::vector<std::size_t> order(x.size());
  for (std::size_t g = 0; g < x.size(); ++g) order[g] = g;
  const std::size_t far = std::min(x.size(), sample / 2);
  std::partial_sort(order.begin(), order.begin() + far, order.end(), [&](std::size_t a, std::size_t b) {
    const double da = (x[a] - anchors[a]).squaredNorm(), db = (x[b] - anchors[b]).squaredNorm();
    return da != db ? da > db : a < b;
  });
  std::vector<std::size_t> chosen(order.begin(), order.begin() + far);
  if (sample > far && x.size() > far) {
    std::sort(order.begin() + far, order.end());
    const std::size_t rest = x.size() - far, step = std::max<std::size_t>(1, rest / (sample - far));
    for (std::size_t i = 0; i < rest && chosen.size() < sample; i += step) chosen.push_back(order[far + i]);
  }
  return chosen;
}

}  // namespace

LinearisedActiveStress::LinearisedActiveStress(std::unique_ptr<ActiveStressSource> field,
                                               const ActiveStressLinearisation& settings)
    : field_(std::move(field)), settings_(settings) {
  if (!settings_.enabled || !settings_.split) return;
  const auto t0 = std::chrono::steady_clock::now();
  near_ = field_->near_part(settings_.near_radius, settings_.near_taper);
  seconds_ += seconds_since(t0);
}

void LinearisedActiveStress::evaluate(const std::vector<Vec3>& points, bool with_gradient,
                                      std::vector<StressSample>& out) const {
  if (!linearised_) {
    field_->evaluate(points, with_gradient, out);
    std::uint64_t pairs = 0;
    for (const auto& s : out) pairs += s.pairs;
    if (pairs > 0) counts_.pairs = pairs, ++counts_.field_evaluations;
    return;
  }
  out.resize(points.size());
  for (std::size_t g = 0; g < points.size(); ++g) {
    out[g].stress = expanded(expansion_[g], points[g] - anchors_[g]);
    out[g].gradient = expansion_[g].gradient;
    out[g].pairs = 0;
  }
  if (!near_) return;
  const std::vector<StressSample>& near = near_at(points, with_gradient);
  for (std::size_t g = 0; g < points.size(); ++g) {
    out[g].stress += near[g].stress;
    if (with_gradient)
      for (int k = 0; k < 3; ++k) out[g].gradient[k] += near[g].gradient[k];
    out[g].pairs = near[g].pairs;
  }
}

// σ_near at the points: kept from expand() when they are the anchors bit for bit (and it has the
// gradient asked for), else evaluated.
const std::vector<StressSample>& LinearisedActiveStress::near_at(const std::vector<Vec3>& points,
                                                                 bool with_gradient) const {
  const bool at_anchors = near_at_anchors_.size() == points.size() && anchors_.size() == points.size() &&
                          (near_at_anchors_gradient_ || !with_gradient) &&
                          std::memcmp(points.data(), anchors_.data(), points.size() * sizeof(Vec3)) == 0;
  if (at_anchors) return near_at_anchors_;
  near_->evaluate(points, with_gradient, near_scratch_);
  return near_scratch_;
}

void LinearisedActiveStress::linearise(const std::vector<Vec3>& points) { expand(points, true); }

void LinearisedActiveStress::refresh(const std::vector<Vec3>& points) { expand(points, false); }

void LinearisedActiveStress::expand(const std::vector<Vec3>& points, bool with_gradient) {
  const auto t0 = std::chrono::steady_clock::now();
  const bool keep_gradient = !with_gradient && linearised_ && expansion_.size() == points.size();
  anchors_ = points;
  std::vector<StressSample> fresh;
  field_->evaluate(anchors_, !keep_gradient, fresh);
  if (near_) {  // the expansion is of σ_rest = σ_A − σ_near
    near_->evaluate(anchors_, !keep_gradient, near_at_anchors_);
    near_at_anchors_gradient_ = !keep_gradient;
    for (std::size_t g = 0; g < fresh.size(); ++g) {
      fresh[g].stress -= near_at_anchors_[g].stress;
      if (!keep_gradient)
        for (int k = 0; k < 3; ++k) fresh[g].gradient[k] -= near_at_anchors_[g].gradient[k];
    }
  }
  if (keep_gradient) {
    for (std::size_t g = 0; g < fresh.size(); ++g) {
      expansion_[g].stress = fresh[g].stress;
      expansion_[g].pairs = fresh[g].pairs;
    }
  } else {
    expansion_ = std::move(fresh);
  }
  linearised_ = true;
  counts_.field_evaluations += 1;
  counts_.gradient_evaluations += keep_gradient ? 0 : 1;
  counts_.pairs = 0;
  for (const auto& s : expansion_) counts_.pairs += s.pairs;
  seconds_ += seconds_since(t0);
}

bool LinearisedActiveStress::exact_enough(const std::vector<Vec3>& points) {
  error_ = 0;
  if (!linearised_) return true;  // the true field itself
  if (!(settings_.tolerance > 0)) return false;
  const auto t0 = std::chrono::steady_clock::now();
  error_ = measure_error(points);
  seconds_ += seconds_since(t0);
  return error_ <= settings_.tolerance;
}

// sqrt(Σ‖σ_model − σ_A‖² / Σ‖σ_A‖²) over the check sample: the measure of the far-field accuracy
// figures, biased towards the points that moved most, so it overestimates the error over all
// points.
double LinearisedActiveStress::measure_error(const std::vector<Vec3>& x) const {
  const std::vector<std::size_t> chosen = check_sample(x, anchors_, settings_.check_points);
  std::vector<Vec3> points;
  for (std::size_t g : chosen) points.push_back(x[g]);
  std::vector<StressSample> truth, near;
  field_->evaluate(points, false, truth);
  if (near_) near_->evaluate(points, false, near);
  double error2 = 0, norm2 = 0;
  for (std::size_t i = 0; i < chosen.size(); ++i) {
    const std::size_t g = chosen[i];
    Mat3 model = expanded(expansion_[g], x[g] - anchors_[g]);
    if (near_) model += near[i].stress;
    error2 += (model - truth[i].stress).squaredNorm();
    norm2 += truth[i].stress.squaredNorm();
  }
  return norm2 > 0 ? std::sqrt(error2 / norm2) : 0.0;
}

}  // namespace angio::mechanics
