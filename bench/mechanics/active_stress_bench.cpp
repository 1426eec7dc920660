// Active stress field: time per batch evaluation at the Gauss points of the 28×7×4 mesh of the 1/8
// gel (or of --divisions nx,ny,nz), for uniformly random sprouts with their 7 images, against the cutoff radius and the far
// field, with the error against the exact no-cutoff sum. Prints markdown tables.
//
//   active_stress_bench [--sprouts 5000,20000] [--divisions 28,7,4] [--sweep] [--taylor] [--split]
//                       [--exponents 1,2,3]
//                                                                 (OMP_NUM_THREADS: threads)
//
// --sweep adds a cell size × opening table for the far field at the largest sprout count;
// --taylor only prints the accuracy of σ_A(x0 + Δ) ≈ σ_A(x0) + ∇σ_A(x0)·Δ for a uniform
// contraction towards the gel centre (what a once-per-solve evaluation would cost);
// --split only prints the near part of the split active stress (docs/mechanics.md, "Split active
// stress": sources within 1.6/b, taper over the outer half, 0.8/b cells): its build and evaluation
// times, and the error of σ_near(x) + σ_rest(x0) + ∇σ_rest(x0)·d against the field at points moved
// by d in random directions, with its ratio to the bound ½(b d)².
// --exponents only prints, per angular exponent N, the exact sum against the default far field
// (binomial angular weight for even N ≤ 8, the Chebyshev interpolant otherwise): times and errors.
#include <omp.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <random>
#include <string>
#include <vector>

#include "geometry/hex_mesh.hpp"
#include "mechanics_service/active_stress/sprout_stress_field.hpp"

using namespace angio::mechanics;
namespace geo = angio::geometry;

namespace {

const Vec3 kGel(10250, 2750, 1500);

// In element order, as the mechanics solver passes them (an element's 8 points in a row).
std::vector<Vec3> gauss_points(std::array<int, 3> divisions) {
  const geo::HexMesh mesh = geo::make_box_mesh(Vec3::Zero(), kGel, divisions);
  const auto rule = geo::hex_gauss_rule(2);
  std::vector<Vec3> x;
  for (std::size_t e = 0; e < mesh.element_count(); ++e) {
    const auto corners = mesh.element_coordinates(e);
    for (const auto& q : rule) x.push_back(geo::hex8_map(corners, q.xi));
  }
  return x;
}

std::vector<Sprout> random_sprouts(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> g;
  std::vector<Sprout> s;
  for (std::size_t i = 0; i < n; ++i)
    s.push_back({{kGel[0] * u(rng), kGel[1] * u(rng), kGel[2] * u(rng)},
                 Vec3(g(rng), g(rng), g(rng)).normalized()});
  return s;
}

struct Timing {
  double seconds;  // best wall time
  double cpu;      // CPU seconds of that run, all threads (stable on a shared machine)
  std::uint64_t pairs;
};

// Best of repeated runs, at least min_total seconds of runs or one run.
Timing time_batch(const SproutStressField& f, const std::vector<Vec3>& x, bool grad,
                  std::vector<StressSample>& out, double min_total = 0.6) {
  double best = 1e300, best_cpu = 0, total = 0;
  int runs = 0;
  do {
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    f.evaluate(x, grad, out);
    const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (dt < best) best_cpu = cpu;
    best = std::min(best, dt);
    total += dt;
    ++runs;
  } while (total < min_total && runs < 10);
  std::uint64_t pairs = 0;
  for (const auto& s : out) pairs += s.pairs;
  return {best, best_cpu, pairs};
}

double stress_error(const std::vector<StressSample>& a, const std::vector<StressSample>& ref) {
  double num = 0, den = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    num += (a[i].stress - ref[i].stress).squaredNorm();
    den += ref[i].stress.squaredNorm();
  }
  return std::sqrt(num / den);
}

double gradient_error(const std::vector<StressSample>& a, const std::vector<StressSample>& ref) {
  double num = 0, den = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      num += (a[i].gradient[k] - ref[i].gradient[k]).squaredNorm();
      den += ref[i].gradient[k].squaredNorm();
    }
  return std::sqrt(num / den);
}

SproutStressParameters gel_parameters() {  // exact sum; callers switch the far field on
  SproutStressParameters p;
  p.far_field = false;
  p.mirror_planes = {{0, kGel[0]}, {1, kGel[1]}, {2, kGel[2]}};
  return p;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The near part as the mechanics backend builds it (SproutFieldSource::near_part).
SproutStressParameters near_part_parameters(SproutStressParameters p) {
  const double radius = 1.6 / p.decay;
  p.far_field = false;
  p.cutoff_radius = radius;
  p.cutoff_taper = 0.5;
  p.cell_size = radius / 2;
  return p;
}

void print_split_table(const std::vector<std::size_t>& counts, const std::vector<Vec3>& x0) {
  std::printf("| sprouts | build full s | build near s | near stress wall s | near +grad wall s | near pairs/point |"
              " d µm | split error (max) | split error / ½(bd)² | whole-field expansion error (max) |\n"
              "|---|---|---|---|---|---|---|---|---|---|\n");
  for (std::size_t n : counts) {
    const auto sprouts = random_sprouts(n, 42);
    SproutStressParameters p = gel_parameters();
    p.far_field = true;
    auto t0 = std::chrono::steady_clock::now();
    const SproutStressField full(sprouts, p);
    const double build_full = seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    const SproutStressField near(sprouts, near_part_parameters(p));
    const double build_near = seconds_since(t0);
    std::vector<StressSample> f0, n0, f1, n1;
    const Timing ts = time_batch(near, x0, false, n0);
    const Timing tg = time_batch(near, x0, true, n0);
    full.evaluate(x0, true, f0);
    std::mt19937_64 rng(7);
    std::normal_distribution<double> g;
    for (double d : {1.0, 3.0, 10.0}) {
      std::vector<Vec3> x1 = x0;
      for (auto& x : x1) x += d * Vec3(g(rng), g(rng), g(rng)).normalized();
      full.evaluate(x1, false, f1);
      near.evaluate(x1, false, n1);
      double split_error = 0, whole_error = 0;
      for (std::size_t i = 0; i < x0.size(); ++i) {
        const Vec3 dx = x1[i] - x0[i];
        Mat3 whole = f0[i].stress, rest = f0[i].stress - n0[i].stress;
        for (int k = 0; k < 3; ++k) {
          whole += dx[k] * f0[i].gradient[k];
          rest += dx[k] * (f0[i].gradient[k] - n0[i].gradient[k]);
        }
        const double scale = f1[i].stress.norm();
        split_error = std::max(split_error, (rest + n1[i].stress - f1[i].stress).norm() / scale);
        whole_error = std::max(whole_error, (whole - f1[i].stress).norm() / scale);
      }
      const double bound = 0.5 * p.decay * p.decay * d * d;
      std::printf("| %zu | %.3f | %.3f | %.4f | %.4f | %.0f | %.0f | %.2e | %.2f | %.2e |\n", n, build_full, build_near,
                  ts.seconds, tg.seconds, double(tg.pairs) / x0.size(), d, split_error, split_error / bound, whole_error);
    }
  }
}

std::vector<double> parse_list(const std::string& list) {
  std::vector<double> out;
  for (std::size_t at = 0; at < list.size();) {
    const std::size_t comma = list.find(',', at);
    out.push_back(std::stod(list.substr(at, comma - at)));
    at = comma == std::string::npos ? list.size() : comma + 1;
  }
  return out;
}

void print_exponent_table(const std::vector<std::size_t>& counts, const std::vector<double>& exponents,
                          const std::vector<Vec3>& points) {
  std::printf("| N | far-field weight | sprouts | exact +grad cpu s | far field +grad cpu s | speed-up |"
              " stress err | gradient err |\n|---|---|---|---|---|---|---|---|\n");
  for (double N : exponents)
    for (std::size_t n : counts) {
      const auto sprouts = random_sprouts(n, 42);
      SproutStressParameters p = gel_parameters();
      p.angular_exponent = N;
      std::vector<StressSample> ref, out;
      const Timing te = time_batch(SproutStressField(sprouts, p), points, true, ref, 0);
      p.far_field = true;
      const SproutStressField far(sprouts, p);
      const Timing tf = time_batch(far, points, true, out);
      const bool even = N == 2 * std::floor(N / 2) && N <= 8;
      std::printf("| %g | %s | %zu | %.3f | %.3f | %.1f | %.2e | %.2e |\n", N,
                  !far.far_field_active() ? "none (exact)" : even ? "binomial" : "Chebyshev", n, te.cpu,
                  tf.cpu, te.cpu / tf.cpu, stress_error(out, ref), gradient_error(out, ref));
      std::fflush(stdout);
    }
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::size_t> counts{5000, 20000};
  std::vector<double> exponents;
  bool sweep = false, taylor = false, split = false;
  std::array<int, 3> divisions{28, 7, 4};
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--taylor")) {
      taylor = true;
    } else if (!std::strcmp(argv[i], "--split")) {
      split = true;
    } else if (!std::strcmp(argv[i], "--exponents") && i + 1 < argc) {
      exponents = parse_list(argv[++i]);
    } else if (!std::strcmp(argv[i], "--divisions") && i + 1 < argc) {
      const std::vector<double> d = parse_list(argv[++i]);
      if (d.size() != 3) return std::fprintf(stderr, "--divisions takes nx,ny,nz\n"), 2;
      for (int a = 0; a < 3; ++a) divisions[a] = static_cast<int>(d[a]);
    } else if (!std::strcmp(argv[i], "--sweep")) {
      sweep = true;
    } else if (!std::strcmp(argv[i], "--sprouts") && i + 1 < argc) {
      counts.clear();
      for (double c : parse_list(argv[++i])) counts.push_back(static_cast<std::size_t>(c));
    } else {
      std::fprintf(stderr, "usage: %s [--sprouts 5000,20000] [--divisions 28,7,4] [--sweep] [--taylor] [--split] "
                   "[--exponents 1,2,3]\n",
                   argv[0]);
      return 2;
    }
  }
  const auto points = gauss_points(divisions);
  std::printf("points %zu, threads %d\n\n", points.size(), omp_get_max_threads());
  if (taylor) {
    std::printf("| sprouts | cutoff µm | contraction ε | max ‖Δ‖ µm | frozen σ(x0) err | Taylor err |\n"
                "|---|---|---|---|---|---|\n");
    for (std::size_t n : counts) {
      SproutStressParameters p = gel_parameters();
      p.far_field = true;  // the recommended default: no cutoff, far field
      const SproutStressField f(random_sprouts(n, 42), p);
      std::vector<StressSample> at0, moved;
      f.evaluate(points, true, at0);
      for (double eps : {1e-4, 1e-3, 3e-3, 1e-2}) {
        std::vector<Vec3> x1 = points;
        double dmax = 0;
        for (auto& x : x1) {
          const Vec3 d = -eps * (x - kGel);  // towards the symmetry corner (the gel centre)
          dmax = std::max(dmax, d.norm());
          x += d;
        }
        f.evaluate(x1, false, moved);
        double num_f = 0, num_t = 0, den = 0;
        for (std::size_t i = 0; i < points.size(); ++i) {
          const Vec3 d = x1[i] - points[i];
          Mat3 lin = at0[i].stress;
          for (int k = 0; k < 3; ++k) lin += d[k] * at0[i].gradient[k];
          num_f += (at0[i].stress - moved[i].stress).squaredNorm();
          num_t += (lin - moved[i].stress).squaredNorm();
          den += moved[i].stress.squaredNorm();
        }
        std::printf("| %zu | none, far field | %.0e | %.1f | %.2e | %.2e |\n", n, eps, dmax,
                    std::sqrt(num_f / den), std::sqrt(num_t / den));
      }
    }
    return 0;
  }
  if (split) {
    print_split_table(counts, points);
    return 0;
  }
  if (!exponents.empty()) {
    print_exponent_table(counts, exponents, points);
    return 0;
  }
  std::printf("wall = best batch wall time; cpu = CPU seconds of that batch over all threads\n\n");
  std::printf("| sprouts | sources | cutoff µm | far field | stress wall s | stress cpu s | "
              "+grad wall s | +grad cpu s | pairs/point | stress err | gradient err |\n"
              "|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (std::size_t n : counts) {
    const auto sprouts = random_sprouts(n, 42);
    std::vector<StressSample> ref, out;
    SproutStressParameters p = gel_parameters();
    const SproutStressField exact(sprouts, p);
    const Timing ref_grad = time_batch(exact, points, true, ref, 0);
    auto row = [&](const SproutStressParameters& q, const char* far_label) {
      const bool reference = q.cutoff_radius == 0 && !q.far_field;
      const SproutStressField f(sprouts, q);
      const Timing ts = time_batch(f, points, false, out);
      const double es = stress_error(out, ref);
      const Timing tg = reference ? ref_grad : time_batch(f, points, true, out);
      const double eg = reference ? 0.0 : gradient_error(out, ref);
      std::printf("| %zu | %zu | %s | %s | %.3f | %.3f | %.3f | %.3f | %.0f | %.2e | %.2e |\n", n,
                  f.source_count(), q.cutoff_radius == 0 ? "none" : std::to_string(int(q.cutoff_radius)).c_str(),
                  far_label, ts.seconds, ts.cpu, tg.seconds, tg.cpu, double(ts.pairs) / points.size(), es, eg);
      std::fflush(stdout);
    };
    for (double rc : {0.0, 1700.0, 2800.0, 4000.0})
      for (bool far : {false, true}) {
        p.cutoff_radius = rc;
        p.far_field = far;
        row(p, far ? "on" : "off");
      }
    // The default far field drops sources beyond 16/b (far_field_reach); this row keeps them all.
    SproutStressParameters every = gel_parameters();
    every.far_field = true;
    every.far_field_reach = 0;
    row(every, "on, every source");
    if (!sweep || n != counts.back()) continue;
    std::printf("\nfar-field sweep, %zu sprouts, no cutoff (errors vs the exact sum)\n\n", n);
    std::printf("| cell µm | opening cells | stress wall s | stress cpu s | +grad wall s | "
                "+grad cpu s | pairs/point | stress err | gradient err |\n"
                "|---|---|---|---|---|---|---|---|---|\n");
    p.cutoff_radius = 2800;
    p.far_field = false;
    std::printf("| exact, r_c 2800 ");
    {
      const SproutStressField f(sprouts, p);
      const Timing ts = time_batch(f, points, false, out);
      const double es = stress_error(out, ref);
      const Timing tg = time_batch(f, points, true, out);
      std::printf("| - | %.3f | %.3f | %.3f | %.3f | %.0f | %.2e | %.2e |\n", ts.seconds,
                  ts.cpu, tg.seconds, tg.cpu, double(ts.pairs) / points.size(), es,
                  gradient_error(out, ref));
    }
    p.far_field = true;
    p.cutoff_radius = 0;
    for (double h : {250.0, 375.0, 500.0, 625.0})
      for (double open : {2.0, 3.0, 4.0}) {
        p.cell_size = h;
        p.far_field_opening = open;
        const SproutStressField f(sprouts, p);
        const Timing ts = time_batch(f, points, false, out);
        const double es = stress_error(out, ref);
        const Timing tg = time_batch(f, points, true, out);
        std::printf("| %.0f | %.0f | %.3f | %.3f | %.3f | %.3f | %.0f | %.2e | %.2e |\n", h, open,
                    ts.seconds, ts.cpu, tg.seconds, tg.cpu, double(ts.pairs) / points.size(), es,
                    gradient_error(out, ref));
        std::fflush(stdout);
      }
  }
  return 0;
}
