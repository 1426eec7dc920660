#include "mechanics_service/backend/finite_strain_backend.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include <omp.h>

#include "mechanics_service/fe/finite_strain_assembly.hpp"
#include "mechanics_service/fe/nodal_fields.hpp"
#include "mechanics_service/solver/newton_solver.hpp"
#include "mechanics_service/solver/reduced_tangent.hpp"

namespace angio::mechanics {

namespace {

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The FE equations on the free dofs of one solve. Constrained dofs follow the continuation:
// u_c(λ) = u_c,start + λ (u_c,prescribed − u_c,start).
class FeProblem final : public NonlinearProblem {
 public:
  FeProblem(FiniteStrainAssembly& a, const DirichletConstraints& c, ReducedTangent& k,
            const std::vector<double>& u_start, PhaseTimes& times, SolverReport& report)
      : a_(a), c_(c), k_(k), u_start_(u_start), times_(times), report_(report) {}

  Eigen::Index size() const override { return Eigen::Index(c_.free_count()); }
  const Eigen::SparseMatrix<double>& tangent() const override { return k_.matrix(); }
  bool tangent_symmetric() const override { return symmetric_; }

  std::vector<double> full(const Eigen::VectorXd& x, double load) const {
    std::vector<double> u(c_.dof_count());
    const auto& pv = c_.prescribed_values();
    for (std::size_t d = 0; d < u.size(); ++d) {
      const auto f = c_.free_index(d);
      u[d] = f >= 0 ? x(f) : u_start_[d] + load * (pv[d] - u_start_[d]);
    }
    return u;
  }

  ProblemEvaluation evaluate(const Eigen::VectorXd& x, double load, bool with_tangent,
                             Eigen::VectorXd& r) override {
    const AssemblyEvaluation ev = a_.evaluate(full(x, load), load, with_tangent);
    times_.active_stress += ev.active_seconds;
    times_.assembly += ev.element_seconds;
    if (ev.field_evaluated && ev.sprout_pairs > 0) {
      report_.sprout_pairs = ev.sprout_pairs;
      ++report_.field_evaluations;
    }
    const auto t0 = std::chrono::steady_clock::now();
    r.resize(size());
    double mag2 = 0;
    for (Eigen::Index f = 0; f < size(); ++f) {
      const auto d = c_.free_dofs()[f];
      r(f) = ev.residual(d);
      mag2 += ev.magnitude(d) * ev.magnitude(d);
    }
    if (with_tangent) symmetric_ = k_.assemble(a_.element_matrices());
    times_.assembly += since(t0);
    ProblemEvaluation out;
    out.residual_norm = r.norm();
    out.roundoff_floor = 1e-13 * std::sqrt(mag2);
    out.inverted = ev.inverted;
    out.inverted_element = ev.min_jacobian_element;
    out.min_jacobian = ev.min_jacobian;
    return out;
  }

 private:
  FiniteStrainAssembly& a_;
  const DirichletConstraints& c_;
  ReducedTangent& k_;
  const std::vector<double>& u_start_;
  PhaseTimes& times_;
  SolverReport& report_;
  bool symmetric_ = true;
};

template <class T>
void put(std::string& s, const T& v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <class T>
T get(const std::string& s, std::size_t& at) {
  if (at + sizeof(T) > s.size()) throw std::invalid_argument("mechanics checkpoint: truncated state");
  T v;
  std::memcpy(&v, s.data() + at, sizeof(T));
  at += sizeof(T);
  return v;
}

}  // namespace

struct FiniteStrainBackend::State {
  MechanicsSetup setup;
  MechanicsParameters parameters;
  std::unique_ptr<DirichletConstraints> constraints;
  std::unique_ptr<FiniteStrainAssembly> assembly;
  std::unique_ptr<ReducedTangent> tangent;
  std::unique_ptr<LinearSolver> linear;  // kept across solves: the pattern never changes
  std::vector<double> u;  // committed total displacement
  // Warm start: the last loaded solve's increment (empty when there is none) and its S(t).
  std::vector<double> last_increment;
  double last_ramp = 0;
  std::uint64_t solves = 0;
  std::array<std::uint32_t, 3> contraction_node{};
  std::array<double, 3> contraction_length{};
  int threads = 1;
};

FiniteStrainBackend::FiniteStrainBackend(ActiveStressFactory factory, bool linearised)
    : factory_(std::move(factory)), linearised_(linearised) {
  if (!factory_) throw std::invalid_argument("finite-strain backend: an active-stress factory is required");
}
FiniteStrainBackend::~FiniteStrainBackend() = default;

void FiniteStrainBackend::initialise(const MechanicsSetup& setup, const MechanicsParameters& p) {
  auto s = std::make_unique<State>();
  s->setup = setup;
  s->parameters = p;
  geometry::validate(s->setup.mesh);
  if (s->setup.mesh.element_count() == 0) throw std::invalid_argument("mechanics: the mesh has no elements");
  const auto& sp = p.solver;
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
  const auto& a = p.active;
  const auto& f = a.field;
  if (!(f.magnitude >= 0) || !(f.decay >= 0) || !(f.angular_exponent >= 0) || !(f.cutoff_radius >= 0))
    throw std::invalid_argument("mechanics.active_stress: a, b, N and the cutoff must be >= 0");
  if (a.time_ramp && !(a.ramp[3] > 0 && std::isfinite(a.ramp[3])))
    throw std::invalid_argument("mechanics.active_stress.ramp: width must be finite and > 0");
  s->threads = sp.threads > 0 ? sp.threads : omp_get_max_threads();
  s->constraints = std::make_unique<DirichletConstraints>(s->setup.mesh, s->setup.faces, s->setup.prescribed);
  s->assembly = std::make_unique<FiniteStrainAssembly>(s->setup.mesh, p.passive, p.viscoelastic, s->threads);
  s->tangent = std::make_unique<ReducedTangent>(s->setup.mesh, *s->constraints);
  s->linear = std::make_unique<LinearSolver>(sp.linear_solver);
  s->u.assign(3 * s->setup.mesh.node_count(), 0.0);
  // Contraction points (model.md §1): where the symmetry planes (max faces) meet a free face
  // (min face), e.g. ε_xx at (x_min, y_max, z_max).
  Eigen::Vector3d lo = s->setup.mesh.nodes[0], hi = lo;
  for (const auto& x : s->setup.mesh.nodes) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  for (int axis = 0; axis < 3; ++axis) {
    Eigen::Vector3d target = hi;
    target(axis) = lo(axis);
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t n = 0; n < s->setup.mesh.node_count(); ++n) {
      const double d = (s->setup.mesh.nodes[n] - target).squaredNorm();
      if (d < best) best = d, s->contraction_node[axis] = std::uint32_t(n);
    }
    s->contraction_length[axis] = hi(axis) - lo(axis);
  }
  s_ = std::move(s);
}

const std::vector<double>& FiniteStrainBackend::displacement() const {
  if (!s_) throw std::logic_error("mechanics: not initialised");
  return s_->u;
}

Eigen::Matrix3d FiniteStrainBackend::passive_cauchy_stress(std::size_t e, int q) const {
  if (!s_) throw std::logic_error("mechanics: not initialised");
  return s_->assembly->passive_cauchy_stress(s_->u, e, q);
}

MechanicsResult FiniteStrainBackend::solve(const MechanicsLoads& loads, double dt) {
  if (!s_) throw std::logic_error("mechanics: solve before initialise");
  const auto t_total = std::chrono::steady_clock::now();
  State& s = *s_;
  const auto& mesh = s.setup.mesh;
  const auto& ap = s.parameters.active;
  const std::size_t ne = mesh.element_count(), nn = mesh.node_count();

  std::vector<double> phi = loads.phi.empty() ? std::vector<double>(ne, 0.0) : loads.phi;
  if (phi.size() != ne) throw std::invalid_argument("mechanics: φ needs one value per element");
  for (double v : phi)
    if (!(v >= 0 && v <= 1)) throw std::invalid_argument("mechanics: φ must be in [0, 1]");
  std::vector<double> rho = loads.density.empty()
                                ? std::vector<double>(nn, ap.density_scale.reference_density)
                                : loads.density;
  if (rho.size() != nn) throw std::invalid_argument("mechanics: density needs one value per node");
  for (double v : rho)
    if (!std::isfinite(v) || v < 0) throw std::invalid_argument("mechanics: density must be finite and >= 0");
  if (!std::isfinite(loads.time_days)) throw std::invalid_argument("mechanics: time must be finite");
  std::vector<Sprout> sprouts = loads.sprouts;
  for (auto& sp : sprouts) {
    if (!sp.position.allFinite() || !sp.direction.allFinite() || !(sp.direction.norm() > 0))
      throw std::invalid_argument("mechanics: sprouts need finite positions and non-zero directions");
    sp.direction.normalize();
  }

  // S(t) s_ρ(ρ(x_q)) per Gauss point, ρ interpolated with the shape functions (reference labels).
  const double ramp = ap.time_ramp ? active_stress_ramp(loads.time_days, ap.ramp) : 1.0;
  const auto& ref = s.assembly->reference();
  std::vector<double> scale(kGaussPoints * ne);
  for (std::size_t e = 0; e < ne; ++e)
    for (int q = 0; q < kGaussPoints; ++q) {
      double r = 0;
      for (int a = 0; a < 8; ++a) r += ref[e].shape[q](a) * rho[mesh.elements[e][a]];
      scale[kGaussPoints * e + q] = ramp * model::density_scale(r, ap.density_scale);
    }
  SproutStressParameters fp = ap.field;
  fp.mirror_planes = ap.symmetry_images ? s.setup.mirror_planes : std::vector<MirrorPlane>{};
  MechanicsResult out;
  out.report.sprouts = std::uint32_t(sprouts.size());
  const auto t_field = std::chrono::steady_clock::now();
  std::unique_ptr<ActiveStressSource> source;
  if (!sprouts.empty() && ap.field.magnitude > 0) source = factory_(sprouts, fp);
  out.times.active_stress += since(t_field);

  const auto& sp = s.parameters.solver;
  const bool frozen = sp.frozen_active_stress && source != nullptr;
  std::unique_ptr<ActiveStressSource> near;
  if (frozen && sp.split_active_stress && !linearised_) {
    const auto t_near = std::chrono::steady_clock::now();
    const double b = fp.decay;
    const double radius = sp.near_radius > 0 ? sp.near_radius : (b > 0 ? 1.6 / b : 400.0);
    near = source->near_part(radius, sp.near_taper);
    out.times.active_stress += since(t_near);
  }
  s.assembly->set_solve(phi, scale, source.get(), dt, near.get());
  s.assembly->begin_solve(s.u);

  FeProblem problem(*s.assembly, *s.constraints, *s.tangent, s.u, out.times, out.report);
  Eigen::VectorXd x(problem.size());
  for (Eigen::Index f = 0; f < problem.size(); ++f) x(f) = s.u[s.constraints->free_dofs()[f]];
  const NewtonSettings& ns = sp.newton;
  NewtonReport nr;
  if (!linearised_ && !frozen) {
    NewtonSolver newton(ns, *s.linear);
    nr = newton.solve(problem, x);
  } else if (!linearised_) {
    // Newton passes on the frozen (first-order) σ_A, refreshed at each pass's end state. A pass
    // that starts within tolerance of the solve's first residual (the true residual there, the
    // expansion being exact at its point) ends the solve.
    NewtonSolver newton(ns, *s.linear);
    const Eigen::VectorXd origin = x;  // the committed state: tolerances are measured from it
    const std::vector<double> u_origin = problem.full(origin, 1.0);
    Eigen::VectorXd r_scratch;
    auto run_passes = [&](Eigen::VectorXd& xs, bool warm) {
      NewtonReport all;
      // Warm: ‖R‖ at the committed state (the cold start's R0) is the reference, so the
      // tolerances mean the same as in a cold solve; evaluated on the frozen model (exact at the
      // predicted state, first order back to the committed one: a scale, not a convergence test).
      double reference = 0;
      for (int pass = 0;; ++pass) {
        // The gradient once per solve; later passes refresh σ_A only (the check of the last pass
        // is the true residual either way).
        out.times.active_stress += s.assembly->freeze_active_stress(problem.full(xs, 1.0), pass == 0);
        out.report.field_evaluations += 1;
        out.report.gradient_evaluations += pass == 0 ? 1 : 0;
        out.report.sprout_pairs = s.assembly->frozen_pairs();
        if (pass == 0 && warm) {
          const auto t0 = std::chrono::steady_clock::now();
          reference = problem.evaluate(origin, 1.0, false, r_scratch).residual_norm;
          const double predicted = problem.evaluate(xs, 1.0, false, r_scratch).residual_norm;
          out.times.assembly += since(t0);
          // A prediction worse than standing still (the sprouts moved a lot, S(t) changed sign)
          // is dropped; the field stays frozen at it and the refresh passes correct that.
          if (!(predicted < reference)) xs = origin, out.report.warm_started = false;
        }
        NewtonReport pr = newton.solve(problem, xs, reference, &origin);
        if (pass == 0) {
          all = pr;
          if (reference == 0) reference = pr.initial_residual;
          all.initial_residual = reference;
        } else {
          all.converged = pr.converged;
          all.iterations += pr.iterations;
          all.cutbacks += pr.cutbacks;
          for (std::size_t i = 0; i < pr.residual_norms.size(); ++i) {
            all.residual_norms.push_back(pr.residual_norms[i]);
            all.displacement_norms.push_back(pr.displacement_norms[i]);
            all.energy_norms.push_back(pr.energy_norms[i]);
          }
          if (!pr.linear_solver.empty()) all.linear_solver = pr.linear_solver;
          all.message = pr.message;
          all.inverted = pr.inverted;
          all.inverted_element = pr.inverted_element;
          all.min_jacobian = pr.min_jacobian;
          all.min_jacobian_element = pr.min_jacobian_element;
          all.factorisation_seconds += pr.factorisation_seconds;
          all.solve_seconds += pr.solve_seconds;
        }
        out.report.active_stress_linearisation_error = 0;
        if (!all.converged || (pass > 0 && pr.iterations == 0) || reference == 0) break;
        // The pass converged on the expansion; if that is within tolerance of the true field at
        // the end state, the refresh would change nothing that matters: accept it.
        if (sp.active_stress_tolerance > 0) {
          const double error = s.assembly->linearisation_error(problem.full(xs, 1.0), sp.linearisation_check_points,
                                                               out.times.active_stress);
          if (error <= sp.active_stress_tolerance) {
            out.report.active_stress_linearisation_error = error;
            break;
          }
        }
        if (pass + 1 >= sp.max_active_stress_refreshes) {
          all.converged = false;
          all.message = "active stress refreshes exhausted (" + std::to_string(pass + 1) + ")";
          break;
        }
      }
      return all;
    };
    const bool warm = sp.warm_start && !s.last_increment.empty() && s.last_increment.size() == u_origin.size();
    if (warm) {
      // Dashpot regime: the increment is proportional to the load, hence to S(t) (kept within
      // ±4× so that a ramp near its zero cannot blow the prediction up).
      double f = s.last_ramp != 0 ? ramp / s.last_ramp : 1.0;
      if (!std::isfinite(f)) f = 1.0;
      f = std::clamp(f, -4.0, 4.0);
      Eigen::VectorXd xw = origin;
      for (Eigen::Index k = 0; k < problem.size(); ++k)
        xw(k) += f * s.last_increment[s.constraints->free_dofs()[k]];
      out.report.warm_started = true;
      NewtonReport wr = run_passes(xw, true);
      if (wr.converged) {
        nr = wr;
        x = xw;
      } else {
        // A prediction that fails (inverts an element, stalls) must not fail a solve a cold start
        // would pass: start over from the committed state.
        out.report.warm_started = false;
        nr = run_passes(x, false);
        nr.iterations += wr.iterations;
      }
    } else {
      nr = run_passes(x, false);
    }
    s.assembly->unfreeze_active_stress();
  } else {
    s.assembly->unfreeze_active_stress();
    // One linear solve with the tangent at the last state (full load, no iteration).
    LinearSolver& linear = *s.linear;
    Eigen::VectorXd r;
    const ProblemEvaluation e0 = problem.evaluate(x, 1.0, true, r);
    auto t0 = std::chrono::steady_clock::now();
    const bool ok = linear.factorize(problem.tangent(), problem.tangent_symmetric());
    nr.factorisation_seconds = since(t0);
    nr.linear_solver = linear.method();
    if (ok && !e0.inverted) {
      t0 = std::chrono::steady_clock::now();
      const Eigen::VectorXd dx = linear.solve(-r);
      nr.solve_seconds = since(t0);
      if (dx.allFinite()) {
        x += dx;
        const ProblemEvaluation e1 = problem.evaluate(x, 1.0, false, r);
        nr.iterations = 1;
        nr.residual_norms = {e0.residual_norm > 0 ? e1.residual_norm / e0.residual_norm : 0.0};
        nr.displacement_norms = {1.0};
        nr.energy_norms = {1.0};
        nr.converged = !e1.inverted;
        nr.inverted = e1.inverted;
        nr.inverted_element = e1.inverted_element;
        nr.min_jacobian = e1.min_jacobian;
        nr.min_jacobian_element = e1.inverted_element;
        nr.message = nr.converged ? "linearised step" : "element inverted (J <= 0)";
      }
    }
    if (!nr.converged && nr.message.empty()) nr.message = "linearised solve failed: " + linear.method();
  }
  out.times.factorisation = nr.factorisation_seconds;
  out.times.linear_solve = nr.solve_seconds;
  auto& rep = out.report;
  rep.converged = nr.converged;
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
  if (!rep.converged) {
    out.times.total = since(t_total);
    return out;  // the committed state is untouched
  }

  const std::vector<double> u_new = problem.full(x, 1.0);
  s.assembly->commit(u_new);
  out.displacement_increment.resize(u_new.size());
  for (std::size_t d = 0; d < u_new.size(); ++d) out.displacement_increment[d] = u_new[d] - s.u[d];
  if (source) {
    s.last_increment = out.displacement_increment;
    s.last_ramp = ramp;
  } else {
    s.last_increment.clear();  // nothing to predict from a solve without active stress
    s.last_ramp = 0;
  }
  s.u = u_new;
  ++s.solves;
  out.displacement = s.u;
  NodalDeformation nd = nodal_deformation(mesh, ref, s.u);
  out.deformation_gradient = std::move(nd.deformation_gradient);
  out.jacobian = std::move(nd.jacobian);
  out.element_jacobian = element_centre_jacobian(mesh, ref, s.u);
  out.element_active_stress.assign(ne, 0.0);
  if (source) {
    std::vector<Vec3> centres(ne);
    for (std::size_t e = 0; e < ne; ++e) centres[e] = mesh.element_coordinates(e, s.u).colwise().mean();
    std::vector<StressSample> samples;
    source->evaluate(centres, false, samples);
    for (std::size_t e = 0; e < ne; ++e) {
      double r = 0;
      for (int a = 0; a < 8; ++a) r += 0.125 * rho[mesh.elements[e][a]];
      out.element_active_stress[e] = ramp * model::density_scale(r, ap.density_scale) * samples[e].stress.norm();
    }
  }
  for (int axis = 0; axis < 3; ++axis) {
    const double v = s.u[3 * s.contraction_node[axis] + axis] / s.contraction_length[axis];
    (axis == 0 ? out.contraction.exx : axis == 1 ? out.contraction.eyy : out.contraction.ezz) = v;
  }
  out.times.total = since(t_total);
  return out;
}

std::string FiniteStrainBackend::checkpoint() const {
  if (!s_) throw std::logic_error("mechanics: checkpoint before initialise");
  std::string out = std::string(kCheckpointFormat) + '\n';
  put(out, s_->solves);
  put(out, std::uint64_t(s_->u.size()));
  for (double v : s_->u) put(out, v);
  const auto& h = s_->assembly->history();
  put(out, std::uint64_t(h.size()));
  for (const auto& g : h)
    for (int i = 0; i < 6; ++i) put(out, g.h(i));
  put(out, std::uint64_t(s_->last_increment.size()));
  for (double v : s_->last_increment) put(out, v);
  put(out, s_->last_ramp);
  return out;
}

void FiniteStrainBackend::restore(const std::string& state) {
  if (!s_) throw std::logic_error("mechanics: restore before initialise");
  const std::string head = std::string(kCheckpointFormat) + '\n';
  const std::string legacy = std::string(kLegacyCheckpointFormat) + '\n';
  const bool current = state.compare(0, head.size(), head) == 0;
  if (!current && state.compare(0, legacy.size(), legacy) != 0)
    throw std::invalid_argument("mechanics checkpoint: not an angio-mechanics/1 or /2 state");
  std::size_t at = current ? head.size() : legacy.size();
  const auto solves = get<std::uint64_t>(state, at);
  const auto nu = get<std::uint64_t>(state, at);
  if (nu != s_->u.size()) throw std::invalid_argument("mechanics checkpoint: state is for another mesh");
  std::vector<double> u(nu);
  for (auto& v : u) v = get<double>(state, at);
  const auto nh = get<std::uint64_t>(state, at);
  if (nh != s_->assembly->history().size()) throw std::invalid_argument("mechanics checkpoint: history size");
  std::vector<ViscoelasticHistory> h(nh);
  for (auto& g : h)
    for (int i = 0; i < 6; ++i) g.h(i) = get<double>(state, at);
  std::vector<double> increment;
  double last_ramp = 0;
  if (current) {
    const auto ni = get<std::uint64_t>(state, at);
    if (ni != 0 && ni != nu) throw std::invalid_argument("mechanics checkpoint: increment size");
    increment.resize(ni);
    for (auto& v : increment) v = get<double>(state, at);
    last_ramp = get<double>(state, at);
  }
  if (at != state.size()) throw std::invalid_argument("mechanics checkpoint: trailing bytes");
  s_->solves = solves;
  s_->u = std::move(u);
  s_->assembly->history() = std::move(h);
  s_->last_increment = std::move(increment);
  s_->last_ramp = last_ramp;
}

// ---------------------------------------------------------------------------------------------

void NoMechanicsBackend::initialise(const MechanicsSetup& setup, const MechanicsParameters&) {
  geometry::validate(setup.mesh);
  nodes_ = setup.mesh.node_count();
  elements_ = setup.mesh.element_count();
}

MechanicsResult NoMechanicsBackend::solve(const MechanicsLoads& loads, double) {
  if (!loads.phi.empty() && loads.phi.size() != elements_)
    throw std::invalid_argument("mechanics: φ needs one value per element");
  if (!loads.density.empty() && loads.density.size() != nodes_)
    throw std::invalid_argument("mechanics: density needs one value per node");
  MechanicsResult r;
  r.displacement_increment.assign(3 * nodes_, 0.0);
  r.displacement.assign(3 * nodes_, 0.0);
  r.deformation_gradient.assign(9 * nodes_, 0.0);
  for (std::size_t n = 0; n < nodes_; ++n)
    for (int i = 0; i < 3; ++i) r.deformation_gradient[9 * n + 4 * i] = 1.0;
  r.jacobian.assign(nodes_, 1.0);
  r.element_active_stress.assign(elements_, 0.0);
  r.element_jacobian.assign(elements_, 1.0);
  r.report.converged = true;
  r.report.linear_solver = "none";
  r.report.message = "no mechanics (growth-only backend)";
  r.report.sprouts = std::uint32_t(loads.sprouts.size());
  return r;
}

std::string NoMechanicsBackend::checkpoint() const { return std::string(kCheckpointFormat) + "\nnone"; }

void NoMechanicsBackend::restore(const std::string& state) {
  if (state != checkpoint() && state != std::string(kLegacyCheckpointFormat) + "\nnone") throw std::invalid_argument("mechanics checkpoint: not a 'none' backend state");
}

std::unique_ptr<MechanicsBackend> make_backend(const std::string& name, ActiveStressFactory factory) {
  if (name.empty() || name == "finite_strain") return std::make_unique<FiniteStrainBackend>(std::move(factory));
  if (name == "small_strain") return std::make_unique<FiniteStrainBackend>(std::move(factory), true);
  if (name == "none") return std::make_unique<NoMechanicsBackend>();
  throw std::invalid_argument("mechanics.backend: unknown backend '" + name +
                              "' (finite_strain, small_strain, none)");
}

}  // namespace angio::mechanics
