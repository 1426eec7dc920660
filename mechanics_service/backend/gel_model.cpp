#include "mechanics_service/backend/gel_model.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <omp.h>

#include "angiocosim/v1/checkpoint.pb.h"
#include "mechanics_service/active_stress/symmetry_sources.hpp"
#include "mechanics_service/fe/nodal_fields.hpp"
#include "protocol/checkpoint_blob.hpp"

namespace angio::mechanics {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

namespace {

// σ_P = J⁻¹ F S Fᵀ of the converged u, averaged over each element's Gauss points, 9 per element
// row-major. Called before the assembly commits, while it still holds H_{n−1}.
std::vector<double> element_passive_cauchy_stress(const FiniteStrainAssembly& a, const std::vector<double>& u) {
  const std::size_t ne = a.mesh().element_count();
  std::vector<double> out(9 * ne, 0.0);
#pragma omp parallel for schedule(static) num_threads(a.threads())
  for (std::size_t e = 0; e < ne; ++e) {
    Eigen::Matrix3d mean = Eigen::Matrix3d::Zero();
    for (int q = 0; q < kGaussPoints; ++q) mean += a.passive_cauchy_stress(u, e, q) / kGaussPoints;
    for (int k = 0; k < 9; ++k) out[9 * e + std::size_t(k)] = mean(k / 3, k % 3);
  }
  return out;
}

void validate_solver(const SolverParameters& sp) {
  if (sp.newton.max_iterations < 1) throw std::invalid_argument("mechanics.solver.max_newton_iterations: must be >= 1");
  if (!(sp.newton.residual_tolerance > 0) || !(sp.newton.displacement_tolerance > 0))
    throw std::invalid_argument("mechanics.solver: tolerances must be > 0");
  if (sp.newton.max_cutbacks < 0) throw std::invalid_argument("mechanics.solver.max_cutbacks: must be >= 0");
  if (!(sp.active_stress_tolerance >= 0) || !std::isfinite(sp.active_stress_tolerance))
    throw std::invalid_argument("mechanics.solver.active_stress_tolerance: must be finite and >= 0");
  if (!(sp.near_radius >= 0) || !std::isfinite(sp.near_radius) || !(sp.near_taper >= 0 && sp.near_taper < 1))
    throw std::invalid_argument("mechanics.solver: near_radius must be >= 0 and near_taper in [0, 1)");
  if (sp.linearisation_check_points < 1)
    throw std::invalid_argument("mechanics.solver.linearisation_check_points: must be >= 1");
}

void validate_active(const ActiveStressParameters& a) {
  const auto& f = a.field;
  if (!(f.magnitude >= 0) || !(f.decay >= 0) || !(f.angular_exponent >= 0) || !(f.cutoff_radius >= 0))
    throw std::invalid_argument("mechanics.active_stress: a, b, N and the cutoff must be >= 0");
  if (a.time_ramp && !(a.ramp[3] > 0 && std::isfinite(a.ramp[3])))
    throw std::invalid_argument("mechanics.active_stress.ramp: width must be finite and > 0");
}

// The speed-up settings of the decorator; the near radius defaults to 1.6/b (docs/mechanics.md,
// "Split active stress"), 400 µm for a field that does not decay.
ActiveStressLinearisation linearisation(const SolverParameters& sp, double decay, bool linearise) {
  ActiveStressLinearisation l;
  l.enabled = linearise;
  l.split = sp.split_active_stress;
  l.near_radius = sp.near_radius > 0 ? sp.near_radius : (decay > 0 ? 1.6 / decay : 400.0);
  l.near_taper = sp.near_taper;
  l.tolerance = sp.active_stress_tolerance;
  l.check_points = sp.linearisation_check_points;
  return l;
}

std::vector<double> element_phi(const MechanicsLoads& loads, std::size_t elements) {
  std::vector<double> phi = loads.phi.empty() ? std::vector<double>(elements, 0.0) : loads.phi;
  if (phi.size() != elements) throw std::invalid_argument("mechanics: φ needs one value per element");
  for (double v : phi)
    if (!(v >= 0 && v <= 1)) throw std::invalid_argument("mechanics: φ must be in [0, 1]");
  return phi;
}

std::vector<double> nodal_density(const MechanicsLoads& loads, std::size_t nodes, double reference) {
  std::vector<double> rho = loads.density.empty() ? std::vector<double>(nodes, reference) : loads.density;
  if (rho.size() != nodes) throw std::invalid_argument("mechanics: density needs one value per node");
  for (double v : rho)
    if (!std::isfinite(v) || v < 0) throw std::invalid_argument("mechanics: density must be finite and >= 0");
  return rho;
}

std::vector<Sprout> unit_sprouts(std::vector<Sprout> sprouts) {
  for (auto& sp : sprouts) {
    if (!sp.position.allFinite() || !sp.direction.allFinite() || !(sp.direction.norm() > 0))
      throw std::invalid_argument("mechanics: sprouts need finite positions and non-zero directions");
    sp.direction.normalize();
  }
  return sprouts;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

FeProblem::FeProblem(FiniteStrainAssembly& a, const DirichletConstraints& c, ReducedTangent& k,
                     const std::vector<double>& u_start, PhaseTimes& times)
    : a_(a), c_(c), k_(k), u_start_(u_start), times_(times) {}

// A node in a local frame (a tilted symmetry plane) has its free unknowns in local components
// and its held ones at 0 (no frame carries a prescribed value); every other dof is global.
std::vector<double> FeProblem::full(const Eigen::VectorXd& x, double load) const {
  std::vector<double> u(c_.dof_count());
  const auto& pv = c_.prescribed_values();
  for (std::size_t d = 0; d < u.size(); ++d) {
    const auto f = c_.free_index(d);
    u[d] = f >= 0 ? x(f) : c_.rotated(d / 3) ? 0.0 : u_start_[d] + load * (pv[d] - u_start_[d]);
  }
  if (c_.has_frames())
    for (std::size_t n = 0; n < u.size() / 3; ++n) c_.to_global(n, &u[3 * n]);
  return u;
}

Eigen::VectorXd FeProblem::free_dofs_of(const std::vector<double>& u) const {
  Eigen::VectorXd x(size());
  if (!c_.has_frames()) {
    for (Eigen::Index f = 0; f < size(); ++f) x(f) = u[c_.free_dofs()[f]];
    return x;
  }
  std::vector<double> local = u;
  for (std::size_t n = 0; n < local.size() / 3; ++n) c_.to_local(n, &local[3 * n]);
  for (Eigen::Index f = 0; f < size(); ++f) x(f) = local[c_.free_dofs()[f]];
  return x;
}

// The residual in each node's local components (Qᵀ R), and a bound on the terms' magnitudes there
// (|Q|ᵀ of the global magnitudes: what the roundoff floor needs).
Eigen::VectorXd FeProblem::local_residual(const Eigen::VectorXd& global) const {
  Eigen::VectorXd r = global;
  if (c_.has_frames())
    for (Eigen::Index n = 0; n < r.size() / 3; ++n) c_.to_local(std::size_t(n), r.data() + 3 * n);
  return r;
}

Eigen::VectorXd FeProblem::local_magnitude(const Eigen::VectorXd& global) const {
  Eigen::VectorXd m = global;
  for (Eigen::Index n = 0; c_.has_frames() && n < m.size() / 3; ++n)
    if (c_.rotated(std::size_t(n))) m.segment<3>(3 * n) = c_.frame(std::size_t(n)).cwiseAbs().transpose() * global.segment<3>(3 * n);
  return m;
}

std::vector<Vec3> FeProblem::gauss_points(const Eigen::VectorXd& x) const {
  return a_.gauss_point_positions(full(x));
}

ProblemEvaluation FeProblem::evaluate(const Eigen::VectorXd& x, double load, bool with_tangent,
                                      Eigen::VectorXd& r) {
  const AssemblyEvaluation ev = a_.evaluate(full(x, load), load, with_tangent);
  times_.active_stress += ev.active_seconds;
  times_.assembly += ev.element_seconds;
  const auto t0 = std::chrono::steady_clock::now();
  r.resize(size());
  double mag2 = 0;
  const Eigen::VectorXd residual = local_residual(ev.residual), magnitude = local_magnitude(ev.magnitude);
  for (Eigen::Index f = 0; f < size(); ++f) {
    const auto d = c_.free_dofs()[f];
    r(f) = residual(d);
    mag2 += magnitude(d) * magnitude(d);
  }
  if (with_tangent) symmetric_ = k_.assemble(a_.element_matrices());
  times_.assembly += seconds_since(t0);
  ProblemEvaluation out;
  out.residual_norm = r.norm();
  out.roundoff_floor = 1e-13 * std::sqrt(mag2);
  out.inverted = ev.inverted;
  out.inverted_element = ev.min_jacobian_element;
  out.min_jacobian = ev.min_jacobian;
  return out;
}

// ---------------------------------------------------------------------------------------------

GelModel::GelModel(const MechanicsSetup& setup, const MechanicsParameters& p) : setup_(setup), parameters_(p) {
  const auto& mesh = setup_.mesh;
  geometry::validate(mesh);
  if (mesh.element_count() == 0) throw std::invalid_argument("mechanics: the mesh has no elements");
  validate_solver(p.solver);
  validate_active(p.active);
  const int threads = p.solver.threads > 0 ? p.solver.threads : omp_get_max_threads();
  constraints_ = std::make_unique<DirichletConstraints>(mesh, setup_.faces, setup_.prescribed);
  assembly_ = std::make_unique<FiniteStrainAssembly>(mesh, p.passive, p.viscoelastic, threads);
  tangent_ = std::make_unique<ReducedTangent>(mesh, *constraints_);
  linear_ = std::make_unique<LinearSolver>(p.solver.linear_solver);
  u_.assign(3 * mesh.node_count(), 0.0);
}

SolveLoads GelModel::prepare_loads(const MechanicsLoads& loads) const {
  const auto& mesh = setup_.mesh;
  const auto& ap = parameters_.active;
  SolveLoads l;
  l.phi = element_phi(loads, mesh.element_count());
  l.density = nodal_density(loads, mesh.node_count(), ap.density_scale.reference_density);
  if (!std::isfinite(loads.time_days)) throw std::invalid_argument("mechanics: time must be finite");
  l.sprouts = unit_sprouts(loads.sprouts);
  l.include_stress = loads.include_stress;
  l.ramp = ap.time_ramp ? active_stress_ramp(loads.time_days, ap.ramp) : 1.0;
  // S(t) s_ρ(ρ(x_q)) per Gauss point, ρ interpolated with the shape functions.
  const auto& ref = assembly_->reference();
  l.scale.resize(kGaussPoints * mesh.element_count());
  for (std::size_t e = 0; e < mesh.element_count(); ++e)
    for (int q = 0; q < kGaussPoints; ++q) {
      double r = 0;
      for (int a = 0; a < 8; ++a) r += ref[e].shape[q](a) * l.density[mesh.elements[e][a]];
      l.scale[kGaussPoints * e + q] = l.ramp * model::density_scale(r, ap.density_scale);
    }
  return l;
}

std::unique_ptr<LinearisedActiveStress> GelModel::active_stress(const SolveLoads& loads,
                                                                const ActiveStressFactory& factory,
                                                                bool linearise, PhaseTimes& times) const {
  const auto& ap = parameters_.active;
  if (loads.sprouts.empty() || !(ap.field.magnitude > 0)) return nullptr;
  const auto t0 = std::chrono::steady_clock::now();
  SproutStressParameters fp = ap.field;
  fp.mirror_planes = ap.symmetry_images ? setup_.mirror_planes : std::vector<MirrorPlane>{};
  const bool model_rules = ap.image_rule == SymmetryImageRule::Reflection && !ap.forward_fan;
  const FieldSources sources =
      model_rules ? FieldSources{} : field_sources(loads.sprouts, fp.mirror_planes, ap.image_rule, ap.forward_fan);
  if (!model_rules) fp.mirror_planes = sources.planes;
  auto field = factory(model_rules ? loads.sprouts : sources.sprouts, fp);
  times.active_stress += seconds_since(t0);
  if (!field) return nullptr;
  return std::make_unique<LinearisedActiveStress>(std::move(field),
                                                  linearisation(parameters_.solver, fp.decay, linearise));
}

FeProblem GelModel::begin_solve(const SolveLoads& loads, const ActiveStressSource* field, double dt,
                                PhaseTimes& times) {
  assembly_->set_solve(loads.phi, loads.scale, field, dt);
  assembly_->begin_solve(u_);
  // Each solve starts on a fresh factorisation (kept only within the solve), so its answer
  // depends on the committed state alone: a run resumed from a checkpoint solves as the
  // uninterrupted one did, to the last bit.
  linear_->forget_kept_factorisation();
  return FeProblem(*assembly_, *constraints_, *tangent_, u_, times);
}

void GelModel::report(const NewtonReport& nr, const LinearisedActiveStress* field, MechanicsResult& out) const {
  auto& rep = out.report;
  rep.converged = nr.converged;
  rep.roundoff_converged = nr.roundoff_converged;
  rep.newton_iterations = nr.iterations;
  rep.cutbacks = nr.cutbacks;
  rep.residual_norms = nr.residual_norms;
  rep.displacement_norms = nr.displacement_norms;
  rep.energy_norms = nr.energy_norms;
  rep.linear_solver = nr.linear_solver.empty() ? "none (no load)" : nr.linear_solver;
  rep.min_jacobian = nr.min_jacobian;
  rep.min_jacobian_element = nr.inverted ? nr.inverted_element : nr.min_jacobian_element;
  rep.inverted = nr.inverted;
  rep.message = nr.message;
  out.times.factorisation = nr.factorisation_seconds;
  out.times.linear_solve = nr.solve_seconds;
  if (!field) return;
  rep.field_evaluations = field->counts().field_evaluations;
  rep.gradient_evaluations = field->counts().gradient_evaluations;
  rep.sprout_pairs = field->counts().pairs;
  out.times.active_stress += field->seconds();
}

void GelModel::commit(const SolveLoads& loads, const std::vector<double>& u_new, MechanicsResult& out) {
  if (loads.include_stress) out.element_cauchy_stress = element_passive_cauchy_stress(*assembly_, u_new);
  assembly_->commit(u_new);
  out.displacement_increment.resize(u_new.size());
  for (std::size_t d = 0; d < u_new.size(); ++d) out.displacement_increment[d] = u_new[d] - u_[d];
  u_ = u_new;
  ++solves_;
}

void GelModel::outputs(const SolveLoads& loads, const LinearisedActiveStress* field, MechanicsResult& out) const {
  const auto& mesh = setup_.mesh;
  const auto& ref = assembly_->reference();
  out.displacement = u_;
  NodalDeformation nd = nodal_deformation(mesh, ref, u_);
  out.deformation_gradient = std::move(nd.deformation_gradient);
  out.jacobian = std::move(nd.jacobian);
  out.element_jacobian = element_centre_jacobian(mesh, ref, u_);
  out.element_active_stress.assign(mesh.element_count(), 0.0);
  if (field) element_active_stress(loads, field->field(), out);
}

// ‖S(t) s_ρ σ_A‖ at each element centre of the committed state, ρ the mean of the corner values.
void GelModel::element_active_stress(const SolveLoads& loads, const ActiveStressSource& field,
                                     MechanicsResult& out) const {
  const auto& mesh = setup_.mesh;
  const std::size_t ne = mesh.element_count();
  std::vector<Vec3> centres(ne);
  for (std::size_t e = 0; e < ne; ++e) centres[e] = mesh.element_coordinates(e, u_).colwise().mean();
  std::vector<StressSample> samples;
  field.evaluate(centres, false, samples);
  for (std::size_t e = 0; e < ne; ++e) {
    double r = 0;
    for (int a = 0; a < 8; ++a) r += 0.125 * loads.density[mesh.elements[e][a]];
    const double scale = loads.ramp * model::density_scale(r, parameters_.active.density_scale);
    out.element_active_stress[e] = scale * samples[e].stress.norm();
    if (out.element_cauchy_stress.empty()) continue;
    for (int k = 0; k < 9; ++k) out.element_cauchy_stress[9 * e + k] += scale * samples[e].stress(k / 3, k % 3);
  }
}

void GelModel::save(angiocosim::v1::MechanicsState& state) const {
  state.set_solves(solves_);
  state.mutable_displacement()->Add(u_.begin(), u_.end());
  auto& h = *state.mutable_viscoelastic_history();
  h.Reserve(int(6 * assembly_->history().size()));
  for (const auto& g : assembly_->history())
    for (int i = 0; i < 6; ++i) h.Add(g.h(i));
}

void GelModel::load(const angiocosim::v1::MechanicsState& state) {
  const auto& u = state.displacement();
  const auto& h = state.viscoelastic_history();
  std::vector<ViscoelasticHistory> history(assembly_->history().size());
  if (std::size_t(u.size()) != u_.size())
    throw std::invalid_argument("mechanics checkpoint: " + std::to_string(u.size()) + " displacement values, the mesh has " +
                                std::to_string(u_.size()) + " dofs");
  if (std::size_t(h.size()) != 6 * history.size())
    throw std::invalid_argument("mechanics checkpoint: " + std::to_string(h.size()) + " history values, the mesh needs " +
                                std::to_string(6 * history.size()));
  checkpoint::require_finite(u, "displacement");
  checkpoint::require_finite(h, "viscoelastic_history");
  for (std::size_t g = 0; g < history.size(); ++g)
    for (int i = 0; i < 6; ++i) history[g].h(i) = h.Get(int(6 * g + i));
  solves_ = state.solves();
  u_.assign(u.begin(), u.end());
  assembly_->history() = std::move(history);
}

}  // namespace angio::mechanics
