#include "growth_service/ecm_field.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace angio::growth {

EcmField::EcmField(std::size_t node_count, double initial_density)
    : theta0_(node_count, Vec3::UnitX()), theta_(node_count, Vec3::UnitX()),
      rho0_(node_count, initial_density), rho_(node_count, initial_density),
      previous_f_(node_count, Mat3::Identity()), previous_j_(node_count, 1.0) {}

void EcmField::seed_random_fibrils(Random& rng) {
  for (auto& t : theta0_) t = rng.unit_vector();
  theta_ = theta0_;
}

void EcmField::set_fibrils(const std::vector<Vec3>& theta) {
  if (theta.size() != theta_.size()) throw std::invalid_argument("EcmField: one fibril per node");
  for (const auto& t : theta)
    if (!(t.norm() > 0) || !t.allFinite()) throw std::invalid_argument("EcmField: fibril of zero length");
  for (std::size_t j = 0; j < theta.size(); ++j) theta0_[j] = theta[j].normalized();
  theta_ = theta0_;
}

void EcmField::mirror_fibrils_xy(const std::vector<std::uint32_t>& image) {
  if (image.size() != theta0_.size()) throw std::invalid_argument("EcmField: one image per node");
  std::vector<Vec3> mirrored(theta0_.size());
  std::vector<bool> hit(theta0_.size(), false);
  for (std::size_t j = 0; j < image.size(); ++j) {
    if (image[j] >= image.size() || hit[image[j]]) throw std::invalid_argument("EcmField: image is no permutation");
    hit[image[j]] = true;
    mirrored[image[j]] = Vec3(theta0_[j](1), theta0_[j](0), theta0_[j](2));
  }
  theta0_ = theta_ = mirrored;
}

void EcmField::set_density(const std::vector<double>& rho) {
  if (rho.size() != rho_.size()) throw std::invalid_argument("EcmField: one density per node");
  for (double r : rho)
    if (!(r > 0) || !std::isfinite(r)) throw std::invalid_argument("EcmField: density must be > 0");
  rho0_ = rho_ = rho;
}

Vec3 EcmField::fibril_at(const std::array<std::uint32_t, 8>& element, const geometry::Hex8Shape& n) const {
  Vec3 t = Vec3::Zero();
  for (int a = 0; a < 8; ++a) t += n(a) * theta_[element[a]];
  const double norm = t.norm();
  return norm > 1e-12 ? Vec3(t / norm) : Vec3::Zero();
}

double EcmField::density_at(const std::array<std::uint32_t, 8>& element, const geometry::Hex8Shape& n) const {
  double r = 0;
  for (int a = 0; a < 8; ++a) r += n(a) * rho_[element[a]];
  return r;
}

Vec3 released_code_fibril(const Mat3& f, const Vec3& theta, int visits) {
  Vec3 t = theta;
  for (int k = 0; k < visits; ++k) {
    const Vec3 next = (f * t).normalized();
    const Vec3 mean = 0.5 * (t + next);
    t = k == 0 || !(mean.norm() > 1e-12) ? next : Vec3(mean.normalized());
  }
  return t;
}

void EcmField::deform(const std::vector<double>& f, const std::vector<double>& jac, FibrilUpdate mode,
                      const std::vector<std::uint8_t>& visits) {
  const std::size_t nn = theta_.size();
  if (mode == FibrilUpdate::TotalFCompounding && visits.size() != nn)
    throw std::invalid_argument("EcmField: total_f_compounding needs the adjacent element count of every node");
  if (f.size() != 9 * nn) throw std::invalid_argument("EcmField: deformation_gradient needs 9 values per node");
  if (jac.size() != nn) throw std::invalid_argument("EcmField: jacobian needs 1 value per node");
  for (std::size_t j = 0; j < nn; ++j) {
    Mat3 fj;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) fj(r, c) = f[9 * j + 3 * r + c];
    if (!fj.allFinite() || !(jac[j] > 0) || !std::isfinite(jac[j]))
      throw std::invalid_argument("EcmField: node " + std::to_string(j) + " has a non-finite F or J <= 0");
    if (mode == FibrilUpdate::TotalDeformation) {
      theta_[j] = (fj * theta0_[j]).normalized();  // Eq. (22)
      rho_[j] = rho0_[j] / jac[j];                 // mass conservation (the paper's (23) misprints J ρ0)
    } else if (mode == FibrilUpdate::TotalFCompounding) {
      theta_[j] = released_code_fibril(fj, theta_[j], visits[j]);
      rho_[j] = rho0_[j] / jac[j];
    } else {
      const Mat3 inc = fj * previous_f_[j].inverse();
      theta_[j] = (inc * theta_[j]).normalized();
      rho_[j] = rho_[j] / (jac[j] / previous_j_[j]);
    }
    previous_f_[j] = fj;
    previous_j_[j] = jac[j];
  }
}

std::vector<double> EcmField::serialize() const {
  std::vector<double> d;
  d.reserve(theta_.size() * 18);
  for (std::size_t j = 0; j < theta_.size(); ++j) {
    for (int k = 0; k < 3; ++k) d.push_back(theta0_[j](k));
    for (int k = 0; k < 3; ++k) d.push_back(theta_[j](k));
    d.push_back(rho0_[j]);
    d.push_back(rho_[j]);
    for (int k = 0; k < 9; ++k) d.push_back(previous_f_[j](k / 3, k % 3));
    d.push_back(previous_j_[j]);
  }
  return d;
}

void EcmField::deserialize(const std::vector<double>& d) {
  if (d.size() != theta_.size() * 18) throw std::invalid_argument("EcmField: checkpoint has the wrong size");
  for (std::size_t j = 0; j < theta_.size(); ++j) {
    const double* p = &d[18 * j];
    theta0_[j] = Vec3(p[0], p[1], p[2]);
    theta_[j] = Vec3(p[3], p[4], p[5]);
    rho0_[j] = p[6];
    rho_[j] = p[7];
    for (int k = 0; k < 9; ++k) previous_f_[j](k / 3, k % 3) = p[8 + k];
    previous_j_[j] = p[17];
  }
}

}  // namespace angio::growth
