#include "protocol/reply_checks.hpp"

#include <cmath>
#include <sstream>

namespace angio::protocol {
namespace {

std::string number(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

// The first value of `values` that is not finite or fails `fits`, as "name[i] is v (why)".
template <typename Values, typename Fits>
std::string first_misfit(const Values& values, const std::string& name, Fits fits, const char* why) {
  for (int i = 0; i < values.size(); ++i) {
    const double v = values.Get(i);
    if (!std::isfinite(v)) return name + "[" + std::to_string(i) + "] is " + number(v);
    if (!fits(v)) return name + "[" + std::to_string(i) + "] is " + number(v) + " (" + why + ")";
  }
  return "";
}

template <typename Values>
std::string first_non_finite(const Values& values, const std::string& name) {
  return first_misfit(values, name, [](double) { return true; }, "");
}

std::string non_finite(double v, const std::string& name) {
  return std::isfinite(v) ? "" : name + " is " + number(v);
}

// Empty fields are allowed where the protocol makes them optional; otherwise `per` per item.
std::string size_problem(int size, std::size_t items, int per, const std::string& name, bool optional) {
  if ((optional && size == 0) || size == static_cast<int>(items) * per) return "";
  return name + " has " + std::to_string(size) + " values, expected " + std::to_string(items * per);
}

// Runs the checks in order and returns the first problem.
template <typename... Checks>
std::string first_of(Checks&&... checks) {
  std::string problem;
  ((problem.empty() ? (void)(problem = checks()) : (void)0), ...);
  return problem;
}

bool fraction(double v) { return v >= 0 && v <= 1; }

std::string sprouts_problem(const v1::Sprouts& s) {
  if (s.positions_size() % 3 != 0) return "sprouts.positions has " + std::to_string(s.positions_size()) + " values";
  return first_of([&] { return size_problem(s.directions_size(), s.positions_size() / 3, 3, "sprouts.directions", false); },
                  [&] { return first_non_finite(s.positions(), "sprouts.positions"); },
                  [&] { return first_non_finite(s.directions(), "sprouts.directions"); });
}

std::string statistics_problem(const v1::GrowthStatistics& st) {
  return first_of([&] { return non_finite(st.time(), "statistics.time"); },
                  [&] { return non_finite(st.total_length(), "statistics.total_length"); },
                  [&] { return st.total_length() >= 0 ? "" : "statistics.total_length is negative"; },
                  [&] { return non_finite(st.mean_phi(), "statistics.mean_phi"); },
                  [&] { return fraction(st.mean_phi()) ? "" : "statistics.mean_phi is outside [0, 1]"; },
                  [&] { return first_non_finite(st.alignment_histogram(), "statistics.alignment_histogram"); });
}

std::string solver_report_problem(const v1::SolverReport& r, double residual_tolerance) {
  const auto& residuals = r.residual_norms();
  return first_of(
      [&] { return first_non_finite(residuals, "report.residual_norms"); },
      [&] { return first_non_finite(r.displacement_norms(), "report.displacement_norms"); },
      [&]() -> std::string {
        if (residual_tolerance <= 0 || residuals.empty() || r.roundoff_converged() ||
            residuals.Get(residuals.size() - 1) <= residual_tolerance)
          return "";
        return "report says converged, but its last relative residual " + number(residuals.Get(residuals.size() - 1)) +
               " exceeds the residual_tolerance " + number(residual_tolerance);
      });
}

}  // namespace

std::string growth_reply_problem(const v1::GrowthReply& reply, std::size_t nodes, std::size_t elements) {
  return first_of(
      [&] { return size_problem(reply.phi_size(), elements, 1, "phi", false); },
      [&] { return first_misfit(reply.phi(), "phi", fraction, "a volume fraction is in [0, 1]"); },
      [&] { return size_problem(reply.density_size(), nodes, 1, "density", true); },
      [&] { return first_misfit(reply.density(), "density", [](double v) { return v > 0; }, "must be > 0"); },
      [&] { return sprouts_problem(reply.sprouts()); },
      [&] { return statistics_problem(reply.statistics()); },
      [&] { return size_problem(reply.fibril_direction_size(), nodes, 3, "fibril_direction", true); },
      [&] { return first_non_finite(reply.fibril_direction(), "fibril_direction"); },
      [&] { return first_non_finite(reply.network().points(), "network.points"); },
      [&] { return first_non_finite(reply.network().age(), "network.age"); });
}

std::string mechanics_reply_problem(const v1::MechanicsReply& reply, std::size_t nodes, std::size_t elements,
                                    double residual_tolerance) {
  const v1::Kinematics& k = reply.kinematics();
  return first_of(
      [&] { return size_problem(k.displacement_size(), nodes, 3, "kinematics.displacement", false); },
      [&] { return size_problem(k.displacement_increment_size(), nodes, 3, "kinematics.displacement_increment", false); },
      [&] { return size_problem(k.deformation_gradient_size(), nodes, 9, "kinematics.deformation_gradient", true); },
      [&] { return size_problem(k.jacobian_size(), nodes, 1, "kinematics.jacobian", true); },
      [&] { return size_problem(reply.element_jacobian_size(), elements, 1, "element_jacobian", true); },
      [&] { return size_problem(reply.active_stress_magnitude_size(), elements, 1, "active_stress_magnitude", true); },
      [&] { return size_problem(reply.element_cauchy_stress_size(), elements, 9, "element_cauchy_stress", true); },
      [&] { return first_non_finite(reply.element_cauchy_stress(), "element_cauchy_stress"); },
      [&] { return first_non_finite(k.displacement(), "kinematics.displacement"); },
      [&] { return first_non_finite(k.displacement_increment(), "kinematics.displacement_increment"); },
      [&] { return first_non_finite(k.deformation_gradient(), "kinematics.deformation_gradient"); },
      [&] { return first_non_finite(k.jacobian(), "kinematics.jacobian"); },
      [&] { return first_misfit(reply.element_jacobian(), "element_jacobian", [](double j) { return j > 0; },
                                "an element with J <= 0 is inverted"); },
      [&] { return first_misfit(reply.active_stress_magnitude(), "active_stress_magnitude",
                                [](double s) { return s >= 0; }, "a norm is >= 0"); },
      [&] { return solver_report_problem(reply.report(), residual_tolerance); });
}

}  // namespace angio::protocol
