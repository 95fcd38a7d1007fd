// SPH dynamics (issue 5): engine/sph.hpp and kernels/sph_physics.hpp. Conservation (momentum to
// round-off, energy within a stated tolerance), the oscillating plate of Gray, Monaghan & Swift
// 2001 (verification.md), a block compressed in uniaxial strain against the elastic solution,
// the order-1 gradient correction on a linear velocity field, the artificial stress against an
// eigen-decomposition, serial == 2 threads bitwise, and bad input.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "engine/error.hpp"
#include "engine/executor.hpp"
#include "engine/particles.hpp"
#include "engine/simd.hpp"
#include "engine/sph.hpp"
#include "kernels/sph_physics.hpp"
#include "scenes/particle_fill.hpp"
#include "scenes/sph_plate.hpp"

namespace blunt {
namespace {

// A block of nx x ny x nz particles of spacing dx (lattice from the origin), material mat.
void add_block(ParticleStore& ps, int nx, int ny, int nz, double dx, double rho, double h_factor,
               std::int32_t mat, const std::array<double, 3>& lo = {0, 0, 0}) {
  LatticeFill f;
  f.dx = dx;
  f.density = rho;
  f.h_factor = h_factor;
  f.material = mat;
  f.origin = lo;
  fill_box(ps, f, lo, {lo[0] + nx * dx, lo[1] + ny * dx, lo[2] + nz * dx});
}

struct Stepper {
  Stepper(SphSystem& s, Executor& e) : sys(s), ex(e) {}
  SphSystem& sys;
  Executor& ex;
  double dt_prev = 0.0, t = 0.0, dt_fixed = 0.0;
  std::int64_t cycle = 0;
  SphDiagnostics last;
  // one cycle; the diagnostics are those of t_n (the cycle just computed)
  void step() {
    sys.compute_forces(ex, dt_prev, cycle, t);
    const double dt = dt_fixed > 0.0 ? dt_fixed : sys.stable_dt();
    sys.integrate(ex, dt_prev, dt);
    last = sys.diagnostics(ex);
    t += dt;
    dt_prev = dt;
    ++cycle;
  }
};

std::array<double, 3> momentum(const ParticleStore& ps) {
  std::array<double, 3> p{0, 0, 0};
  for (std::size_t i = 0; i < ps.size(); ++i) {
    p[0] += ps.mass[i] * ps.vx[i];
    p[1] += ps.mass[i] * ps.vy[i];
    p[2] += ps.mass[i] * ps.vz[i];
  }
  return p;
}

// sum m x_{n+1} x v_{n+1/2}: the leapfrog's exact invariant for central pair forces
std::array<double, 3> angular_momentum(const ParticleStore& ps) {
  std::array<double, 3> l{0, 0, 0};
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const double m = ps.mass[i];
    l[0] += m * (ps.y[i] * ps.vz[i] - ps.z[i] * ps.vy[i]);
    l[1] += m * (ps.z[i] * ps.vx[i] - ps.x[i] * ps.vz[i]);
    l[2] += m * (ps.x[i] * ps.vy[i] - ps.y[i] * ps.vx[i]);
  }
  return l;
}

// A free elastic block (E 1 MPa, nu 0.3: c = 36.7 m/s) of 8^3 particles, dx = 1 mm, centred on
// the origin, with velocity v0 + A (x - centre): shear, rotation and some compression.
ParticleStore free_block(double h_factor = 1.3, bool translation = true) {
  ParticleStore ps;
  add_block(ps, 8, 8, 8, 1e-3, 1000.0, h_factor, 0, {-4e-3, -4e-3, -4e-3});
  const double a[3][3] = {{-3.0, 20.0, 0.0}, {-10.0, 2.0, 15.0}, {5.0, -5.0, 1.0}};  // 1/s
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const double x[3] = {ps.x[i], ps.y[i], ps.z[i]};
    double v[3] = {0.0, 0.0, 0.0};
    if (translation) v[0] = 0.3, v[1] = -0.2, v[2] = 0.1;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) v[r] += a[r][c] * x[c];
    ps.vx[i] = v[0];
    ps.vy[i] = v[1];
    ps.vz[i] = v[2];
  }
  return ps;
}

std::vector<SphMaterial> elastic(double e = 1e6, double nu = 0.3) {
  return {SphMaterial::from_young(1000.0, e, nu, "block")};
}

TEST(SphDynamics, MomentumConservedToRoundOff) {
  for (const bool correction : {false, true}) {
    SCOPED_TRACE(correction ? "gradient correction" : "no correction");
    ParticleStore ps = free_block();
    SphOptions opt;
    opt.gradient_correction = correction;
    opt.skin_ratio = 0.1;  // several rebuilds in the run
    Executor ex(1);
    SphSystem sys(ps, elastic(), opt);
    sys.initialize(ex);
    const auto p0 = momentum(ps);
    const auto l0 = angular_momentum(ps);
    double scale = 0.0, lscale = 0.0;  // sum m |v|, sum m |x||v|
    for (std::size_t i = 0; i < ps.size(); ++i) {
      const double v = std::hypot(ps.vx[i], ps.vy[i], ps.vz[i]);
      scale += ps.mass[i] * v;
      lscale += ps.mass[i] * v * std::hypot(ps.x[i], ps.y[i], ps.z[i]);
    }
    Stepper run{sys, ex};
    double dp_max = 0.0, dl_max = 0.0, fsum = 0.0;
    for (int k = 0; k < 300; ++k) {
      run.step();
      const auto p = momentum(ps);
      const auto l = angular_momentum(ps);
      for (int d = 0; d < 3; ++d) {
        dp_max = std::max(
            dp_max, std::abs(p[static_cast<std::size_t>(d)] - p0[static_cast<std::size_t>(d)]));
        dl_max = std::max(
            dl_max, std::abs(l[static_cast<std::size_t>(d)] - l0[static_cast<std::size_t>(d)]));
      }
      if (k == 100)
        for (std::size_t i = 0; i < ps.size(); ++i) fsum += std::abs(ps.fx[i]);
    }
    EXPECT_GT(fsum * run.dt_prev, 1e-3 * scale);  // the forces are not trivial
    EXPECT_GT(sys.neighbours().builds(), 2);
    EXPECT_LT(dp_max / scale, 1e-12);
    // angular momentum: the stress makes the pair forces non-central; the total torque is
    // -sum_i m_i eps : (Gamma_i sr_i) (Gamma_i the kernel's second moment,
    // kernels/sph_physics.hpp), zero where Gamma_i ~ rho_i I (the bulk) but not at the surface, so
    // it is conserved to the discretisation error only: much better with the corrected
    // (surface-exact) strain rates
    EXPECT_LT(dl_max / lscale, correction ? 1e-3 : 3e-2);
    RecordProperty("momentum_error", std::to_string(dp_max / scale));
    RecordProperty("angular_momentum_error", std::to_string(dl_max / lscale));
    std::printf("[ info ] %s: |dP|/sum m|v| = %.3g, |dL|/sum m|x||v| = %.3g\n",
                correction ? "corrected" : "plain", dp_max / scale, dl_max / lscale);
  }
}

TEST(SphDynamics, EnergyConservedInAFreeElasticBlock) {
  // kinetic + internal (elastic work, artificial-stress work and viscous heating) of the free
  // block with its velocity gradient (no translation), over 1000 cycles at CFL 0.3 (about 14
  // wave transits) and over the same time at CFL 0.15. The leapfrog with the trapezoidal stress
  // power keeps the error bounded (no drift) and shrinking with dt: measured 3.1e-4 and 1.3e-4
  // of E0 (the viscous heating, taken at v_{n-1/2}, is the first-order part).
  struct Case {
    SphKernel kernel;
    double cfl;
  };
  const Case cases[3] = {
      {SphKernel::CubicSpline, 0.3}, {SphKernel::CubicSpline, 0.15}, {SphKernel::WendlandC2, 0.3}};
  double err_cubic[2] = {0.0, 0.0};
  for (int c = 0; c < 3; ++c) {
    const SphKernel kernel = cases[c].kernel;
    SCOPED_TRACE(sph_kernel_name(kernel));
    ParticleStore ps = free_block(kernel == SphKernel::WendlandC2 ? 1.5 : 1.3, false);
    SphOptions opt;
    opt.kernel = kernel;
    opt.cfl = cases[c].cfl;
    Executor ex(1);
    SphSystem sys(ps, elastic(), opt);
    sys.initialize(ex);
    Stepper run(sys, ex);
    run.step();
    const double e0 = run.last.kinetic + run.last.internal;
    double err = 0.0, ie_max = 0.0;
    const int cycles = static_cast<int>(std::lround(1000 * 0.3 / opt.cfl));
    for (int k = 0; k < cycles; ++k) {
      run.step();
      err = std::max(err, std::abs(run.last.kinetic + run.last.internal - e0));
      ie_max = std::max(ie_max, run.last.internal);
    }
    EXPECT_GT(ie_max, 0.1 * e0);  // energy did go into the stress (and heat)
    EXPECT_LT(err / e0, 5e-4);
    if (kernel == SphKernel::CubicSpline) err_cubic[c] = err / e0;
    std::printf(
        "[ info ] %s, cfl %.2f: max |E - E0| / E0 = %.3g over %lld cycles, IE max %.3g "
        "E0\n",
        sph_kernel_name(kernel), opt.cfl, err / e0, static_cast<long long>(run.cycle), ie_max / e0);
  }
  EXPECT_GT(err_cubic[0] / err_cubic[1], 1.8);  // halving dt more than halves the error
}

TEST(SphDynamics, OscillatingPlatePeriod) {
  // The plate of Gray, Monaghan & Swift (verification.md, scenes/sph_plate.hpp) at 4 and 6
  // particles across the thickness (dx = 5 and 3.3 mm; the 10 of the paper run as BM_SphPlate in
  // bench/bench_sph.cpp, about a minute). The corrected formulation (the default) converges at
  // about second order in dx from above (measured: +36 %, +16 %, +6.5 % at 4, 6, 10 particles;
  // Timoshenko shear and rotary inertia add ~0.7 % at L/H = 10), so the test asserts the
  // convergence and the Richardson extrapolate T6 + (T6 - T4) / ((6/4)^2 - 1) against 0.2541 s
  // within 5 %. CFL 0.6: the period is the same as at 0.3 to 4 digits, in half the cycles.
  double t[2] = {0.0, 0.0};
  const int layers[2] = {4, 6};
  Executor ex(2);
  double theory = 0.0;
  for (int k = 0; k < 2; ++k) {
    SphPlateSpec spec;
    spec.layers = layers[k];
    spec.options.cfl = 0.6;
    spec.options.chunk = 32;  // (a few hundred real particles: both threads get work)
    const SphPlateResult r = run_sph_plate(spec, ex);
    theory = r.period_theory;
    t[k] = r.period;
    std::printf(
        "[ info ] plate %d layers: T = %.4f s (theory %.4f, %+.2f %%), %lld cycles, %zu "
        "real particles, max energy error %.3g\n",
        layers[k], r.period, r.period_theory, 100.0 * (r.period / r.period_theory - 1.0),
        static_cast<long long>(r.cycles), r.real_particles, r.max_energy_error);
    ASSERT_GT(r.period, 0.0) << "no period found";
    EXPECT_LT(r.max_energy_error, 1e-3);
  }
  EXPECT_NEAR(theory, 0.2541, 1e-4);
  EXPECT_GT(t[0], t[1]);           // converging from above
  EXPECT_LT(t[1] / theory, 1.25);  // 6 particles across: within 25 %
  const double extrapolated = t[1] + (t[1] - t[0]) / (2.25 - 1.0);
  std::printf("[ info ] plate: Richardson extrapolate %.4f s (%+.2f %%)\n", extrapolated,
              100.0 * (extrapolated / theory - 1.0));
  EXPECT_NEAR(extrapolated / theory, 1.0, 0.05);
}

// Uniaxial strain: a block periodic in y and z (images) between a fixed wall (x < 0) and a
// piston (x > L), both three fixed layers (with SphOptions::boundary_extrapolation, the
// default: without it the walls' one-sided stress drove a static odd-even staircase of layer
// gaps, 0 and 2 eps alternately, through the whole block). The piston moves in -x with a smooth
// velocity ramp to a displacement d, then holds while the viscosity damps the waves. Elastic
// solution (small strain): sigma_xx = -M eps, sigma_yy = sigma_zz = -lambda eps, M = K + 4/3 G,
// lambda = K - 2/3 G, eps measured from the interior particles' positions (their x spacing).
TEST(SphDynamics, ConfinedBlockUniaxialStrain) {
  const double dx = 1e-3, rho0 = 1000.0, young = 1e6, nu = 0.3;
  const int nx = 16, ny = 4, nz = 4, wall = 3;
  ParticleStore ps;
  add_block(ps, wall, ny, nz, dx, rho0, 1.3, 1, {-wall * dx, 0, 0});  // fixed wall
  add_block(ps, nx, ny, nz, dx, rho0, 1.3, 0, {0, 0, 0});             // the block
  add_block(ps, wall, ny, nz, dx, rho0, 1.3, 2, {nx * dx, 0, 0});     // piston
  const std::size_t n_real = ps.size();
  std::vector<SphImage> images;
  const double ly = ny * dx, lz = nz * dx;
  for (int a = -1; a <= 1; ++a)
    for (int b = -1; b <= 1; ++b) {
      if (a == 0 && b == 0) continue;
      for (std::size_t k = 0; k < n_real; ++k) {
        const std::size_t i = ps.size();
        ps.resize(i + 1);
        images.push_back(
            {static_cast<std::int32_t>(i), static_cast<std::int32_t>(k), {0.0, a * ly, b * lz}});
        ps.x[i] = ps.x[k];
        ps.y[i] = ps.y[k] + a * ly;
        ps.z[i] = ps.z[k] + b * lz;
        ps.rho[i] = ps.rho[k];
        ps.ext_id[i] = -static_cast<std::int64_t>(i);
      }
    }
  std::vector<SphMaterial> mats(3, SphMaterial::from_young(rho0, young, nu, "block"));
  mats[1].fixed = mats[2].fixed = true;
  mats[1].name = "wall";
  mats[2].name = "piston";
  const double k_bulk = mats[0].bulk_modulus, g = mats[0].shear_modulus;
  const double m_mod = k_bulk + 4.0 / 3.0 * g, lam = k_bulk - 2.0 / 3.0 * g;
  Executor ex(1);
  SphSystem sys(ps, mats, {});
  sys.set_images(images);
  sys.initialize(ex);

  const double c = mats[0].wave_speed(), transit = nx * dx / c;
  const double t_ramp = 8.0 * transit, t_hold = 8.0 * transit;
  const double d = 0.005 * nx * dx;  // 0.5 % nominal strain
  // v(t) = -vmax sin^2(pi t / t_ramp): displacement d over the ramp, smooth start and stop
  const double vmax = 2.0 * d / t_ramp;
  Stepper run{sys, ex};
  double sxx = 0.0, syy = 0.0, szz = 0.0, eps = 0.0, samples = 0.0, eps_rho = 0.0;
  // interior layers for the strain and the stresses: 4 .. 11 of 0 .. 15
  const auto layer = [&](std::size_t i) { return static_cast<int>(std::floor(ps.x[i] / dx)); };
  std::vector<int> layer0(n_real);
  for (std::size_t i = 0; i < n_real; ++i) layer0[i] = layer(i);
  const int la = 4, lb = 12;
  double w_final = 0.0, e_final = 0.0;
  while (run.t < t_ramp + t_hold) {
    // the piston's velocity over [t_n, t_n+1] at the midpoint (approximately: the step is
    // known only after compute_forces; dt is nearly constant here)
    const double tm = run.t + 0.5 * run.dt_prev;
    const double s = std::sin(3.14159265358979323846 * std::min(tm, t_ramp) / t_ramp);
    sys.materials()[2].velocity = {tm < t_ramp ? -vmax * s * s : 0.0, 0.0, 0.0};
    run.step();
    if (run.t > t_ramp + 0.5 * t_hold) {
      double xa = 0.0, xb = 0.0, na = 0.0, nb = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0, cnt = 0.0,
             erho = 0.0;
      for (std::size_t i = 0; i < n_real; ++i) {
        if (ps.material[i] != 0) continue;
        if (layer0[i] == la) xa += ps.x[i], na += 1.0;
        if (layer0[i] == lb) xb += ps.x[i], nb += 1.0;
        if (layer0[i] >= la && layer0[i] <= lb) {
          s1 += ps.sxx[i] - ps.p[i];
          s2 += ps.syy[i] - ps.p[i];
          s3 += ps.szz[i] - ps.p[i];
          erho += 1.0 - rho0 / ps.rho[i];
          cnt += 1.0;
        }
      }
      eps += 1.0 - (xb / nb - xa / na) / ((lb - la) * dx);
      sxx += s1 / cnt;
      syy += s2 / cnt;
      szz += s3 / cnt;
      samples += 1.0;
      eps_rho += erho / cnt;
    }
    w_final = run.last.boundary_work;
    e_final = run.last.kinetic + run.last.internal;
  }
  eps /= samples;
  eps_rho /= samples;
  sxx /= samples;
  syy /= samples;
  szz /= samples;
  std::printf(
      "[ info ] uniaxial strain: eps = %.5f (from the density %.5f; nominal 0.005), sxx = %.1f Pa "
      "(-M eps = "
      "%.1f, %+.2f %%), syy = %.1f szz = %.1f Pa (-lambda eps = %.1f, %+.2f %%), "
      "%lld cycles; work %.4g J, E %.4g J\n",
      eps, eps_rho, sxx, -m_mod * eps, 100.0 * (sxx / (-m_mod * eps) - 1.0), syy, szz, -lam * eps,
      100.0 * (syy / (-lam * eps) - 1.0), static_cast<long long>(run.cycle), w_final, e_final);
  // the interior takes the nominal strain d / L up to the walls' share (a layer or so each)
  EXPECT_NEAR(eps, 0.005, 0.0006);
  EXPECT_NEAR(eps_rho / eps, 1.0, 0.01);  // the continuity density agrees with the positions
  EXPECT_NEAR(sxx / (-m_mod * eps), 1.0, 0.02);
  EXPECT_NEAR(syy / (-lam * eps), 1.0, 0.03);
  EXPECT_NEAR(szz / (-lam * eps), 1.0, 0.03);
  // energy balance: the piston's work is in the block (elastic + heat + kinetic)
  EXPECT_GT(w_final, 0.0);
  EXPECT_NEAR(e_final / w_final, 1.0, 0.01);
}

// A linear velocity field v = A x: with the order-1 correction every particle's velocity
// gradient is A to round-off (surface particles included), so one step from zero stress gives
// s = 2 G dt dev(sym A) everywhere; without it only the interior is close (the lattice moment
// of the cubic spline is 0.65 % off at h/dx = 1.3, and the lattice is jittered by 0.1 dx) and
// the surface is not.
TEST(SphDynamics, GradientCorrectionIsExactForLinearFields) {
  const double a[3][3] = {{0.7, 2.0, -1.0}, {0.5, -0.3, 1.5}, {-2.0, 0.4, 0.2}};
  const double dt = 1e-6, g_mod = 1e5;
  const double tr = (a[0][0] + a[1][1] + a[2][2]) / 3.0;
  const double dev[6] = {a[0][0] - tr,
                         a[1][1] - tr,
                         a[2][2] - tr,
                         0.5 * (a[0][1] + a[1][0]),
                         0.5 * (a[1][2] + a[2][1]),
                         0.5 * (a[2][0] + a[0][2])};
  for (const bool correction : {true, false}) {
    ParticleStore ps;
    add_block(ps, 8, 8, 8, 1e-3, 1000.0, 1.3, 0);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> jitter(-1e-4, 1e-4);
    for (std::size_t i = 0; i < ps.size(); ++i) {
      ps.x[i] += jitter(rng);
      ps.y[i] += jitter(rng);
      ps.z[i] += jitter(rng);
      const double x[3] = {ps.x[i], ps.y[i], ps.z[i]};
      double v[3] = {0, 0, 0};
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) v[r] += a[r][c] * x[c];
      ps.vx[i] = v[0];
      ps.vy[i] = v[1];
      ps.vz[i] = v[2];
    }
    SphMaterial mat = SphMaterial::from_young(1000.0, 2.6e5, 0.3);
    mat.shear_modulus = g_mod;
    SphOptions opt;
    opt.gradient_correction = correction;
    Executor ex(1);
    SphSystem sys(ps, {mat}, opt);
    sys.initialize(ex);
    sys.compute_forces(ex, dt);
    double err_all = 0.0, err_interior = 0.0;
    int n_interior = 0;
    for (std::size_t i = 0; i < ps.size(); ++i) {
      const double s[6] = {ps.sxx[i], ps.syy[i], ps.szz[i], ps.sxy[i], ps.syz[i], ps.szx[i]};
      double e = 0.0;
      for (int k = 0; k < 6; ++k) e = std::max(e, std::abs(s[k] - 2.0 * g_mod * dt * dev[k]));
      e /= 2.0 * g_mod * dt * 2.0;  // relative to the largest component (|dev| <= 2)
      err_all = std::max(err_all, e);
      // interior: the full support (2.6 dx) inside the block, 8 particles
      const auto in = [](double v) { return v > 2.7e-3 && v < 5.3e-3; };
      if (in(ps.x[i]) && in(ps.y[i]) && in(ps.z[i])) {
        err_interior = std::max(err_interior, e);
        ++n_interior;
      }
    }
    std::printf("[ info ] %s: max relative stress error %.3g (all), %.3g (interior)\n",
                correction ? "corrected" : "plain", err_all, err_interior);
    EXPECT_EQ(n_interior, 8);
    if (correction) {
      EXPECT_LT(err_all, 1e-9);
    } else {
      EXPECT_LT(err_interior, 0.1);  // jittered lattice: a few % in the interior
      EXPECT_GT(err_all, 0.2);       // and much worse at the surface: the test can fail
    }
  }
}

// R = -eps / rho^2 sigma^+ against Eigen's eigen-decomposition, for random stresses (tension,
// compression, mixed, repeated eigenvalues).
TEST(SphDynamics, ArtificialStressIsThePositivePart) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1e4, 1e4);
  const double rho = 1100.0, eps = 0.3;
  for (int t = 0; t < 500; ++t) {
    Sym6<double> s{u(rng), u(rng), u(rng), u(rng), u(rng), u(rng)};
    if (t % 5 == 1) s = {2e3, 2e3, -1e3, 0, 0, 0};  // repeated eigenvalue
    if (t % 5 == 2) s = {-s.xx - 3e4, -s.yy - 3e4, -s.zz - 3e4, 0.1 * s.xy, 0.1 * s.yz, 0.1 * s.zx};
    Eigen::Matrix3d m;
    m << s.xx, s.xy, s.zx, s.xy, s.yy, s.yz, s.zx, s.yz, s.zz;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(m);
    const Eigen::Vector3d lp = es.eigenvalues().cwiseMax(0.0);
    const Eigen::Matrix3d ref =
        (-eps / (rho * rho)) * es.eigenvectors() * lp.asDiagonal() * es.eigenvectors().transpose();
    const Sym6<double> r = sph_artificial_stress(s, rho, eps);
    const double scale = eps / (rho * rho) * 3e4;
    EXPECT_NEAR(r.xx, ref(0, 0), 1e-9 * scale) << t;
    EXPECT_NEAR(r.yy, ref(1, 1), 1e-9 * scale) << t;
    EXPECT_NEAR(r.zz, ref(2, 2), 1e-9 * scale) << t;
    EXPECT_NEAR(r.xy, ref(0, 1), 1e-9 * scale) << t;
    EXPECT_NEAR(r.yz, ref(1, 2), 1e-9 * scale) << t;
    EXPECT_NEAR(r.zx, ref(2, 0), 1e-9 * scale) << t;
  }
}

// The branch-free lane form of the artificial stress (the rate pass's batches of 8 particles)
// selects the scalar function's cases in its order: with T = double it gives the scalar bits for
// every stress; in SIMD lanes the same bits for the definite and zero stresses (no library
// function on that path) and the same values to round-off where the lanes' acos is used.
TEST(SphDynamics, ArtificialStressLanesEqualTheScalarFunction) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1e4, 1e4);
  const double rho = 1050.0, eps = 0.3;
  std::vector<Sym6<double>> cases;
  for (int t = 0; t < 400; ++t) {
    Sym6<double> s{u(rng), u(rng), u(rng), u(rng), u(rng), u(rng)};
    if (t % 8 == 1) s = {3e3 + std::abs(s.xx), 3e3 + std::abs(s.yy), 3e3 + std::abs(s.zz),
                         0.1 * s.xy, 0.1 * s.yz, 0.1 * s.zx};  // tension: positive definite
    if (t % 8 == 2) s = {-3e3 - std::abs(s.xx), -3e3 - std::abs(s.yy), -3e3 - std::abs(s.zz),
                         0.1 * s.xy, 0.1 * s.yz, 0.1 * s.zx};  // compression
    if (t % 8 == 3) s = {2e3, 2e3, -1e3, 0, 0, 0};             // repeated eigenvalue
    if (t % 8 == 4) s = {0, 0, 0, 0, 0, 0};
    if (t % 8 == 5) s = 1e-120 * s;                            // tiny (its minors underflow)
    cases.push_back(s);
  }
  int definite = 0;
  for (const Sym6<double>& s : cases) {
    const Sym6<double> a = sph_artificial_stress(s, rho, eps);
    const Sym6<double> b = sph_artificial_stress_lanes(s, rho, eps);
    const double va[6] = {a.xx, a.yy, a.zz, a.xy, a.yz, a.zx};
    const double vb[6] = {b.xx, b.yy, b.zz, b.xy, b.yz, b.zx};
    for (int k = 0; k < 6; ++k) ASSERT_EQ(std::memcmp(&va[k], &vb[k], 8), 0) << k;
    const double m2 = s.xx * s.yy - s.xy * s.xy;
    definite += m2 > 0.0 && std::abs(s.xx) > 2e3 ? 1 : 0;
  }
  EXPECT_GT(definite, 50);
#if BLUNT_ENABLE_SIMD
  using B = simd::Batch;
  constexpr std::size_t w = simd::kLanes;
  for (std::size_t c0 = 0; c0 + w <= cases.size(); c0 += w) {
    alignas(64) double in[6][w];
    for (std::size_t l = 0; l < w; ++l) {
      const Sym6<double>& s = cases[c0 + l];
      const double v[6] = {s.xx, s.yy, s.zz, s.xy, s.yz, s.zx};
      for (int k = 0; k < 6; ++k) in[k][l] = v[k];
    }
    const Sym6<B> sb{B::load_aligned(in[0]), B::load_aligned(in[1]), B::load_aligned(in[2]),
                     B::load_aligned(in[3]), B::load_aligned(in[4]), B::load_aligned(in[5])};
    const Sym6<B> rb = sph_artificial_stress_lanes(sb, B(rho), eps);
    alignas(64) double out[6][w];
    rb.xx.store_aligned(out[0]);
    rb.yy.store_aligned(out[1]);
    rb.zz.store_aligned(out[2]);
    rb.xy.store_aligned(out[3]);
    rb.yz.store_aligned(out[4]);
    rb.zx.store_aligned(out[5]);
    for (std::size_t l = 0; l < w; ++l) {
      const Sym6<double>& s = cases[c0 + l];
      const Sym6<double> a = sph_artificial_stress(s, rho, eps);
      const double va[6] = {a.xx, a.yy, a.zz, a.xy, a.yz, a.zx};
      double smax = 0.0;
      for (const double v : {s.xx, s.yy, s.zz, s.xy, s.yz, s.zx}) smax = std::max(smax, std::abs(v));
      const double tol = 1e-13 * eps * smax / (rho * rho);
      const bool exact = (c0 + l) % 8 == 1 || (c0 + l) % 8 == 2 || (c0 + l) % 8 == 4;
      for (int k = 0; k < 6; ++k) {
        if (exact)
          EXPECT_EQ(std::memcmp(&va[k], &out[k][l], 8), 0) << c0 + l << " " << k;
        else
          EXPECT_NEAR(out[k][l], va[k], tol) << c0 + l << " " << k;
      }
    }
  }
#endif
}

// R is positively homogeneous in sigma: a stress scaled down to 1e-105 Pa (a particle at rest
// beside a moving one; its minors and eigenvalue cubes underflow) gives the scaled result, finite,
// not NaN; zero gives zero.
TEST(SphDynamics, ArtificialStressOfTinyStressesScales) {
  const double rho = 1000.0, eps = 0.3;
  const Sym6<double> zero = sph_artificial_stress(Sym6<double>{0, 0, 0, 0, 0, 0}, rho, eps);
  EXPECT_EQ(zero.xx, 0.0);
  EXPECT_EQ(zero.zx, 0.0);
  const Sym6<double> mixed{-1.403, -2.841, 2.972, -1.682, 1.219, 1.081};  // of the case-B failure
  const Sym6<double> ref = sph_artificial_stress(mixed, rho, eps);
  for (const double f : {1e-105, 1e-150, 1e-200, 1e150}) {
    const Sym6<double> r = sph_artificial_stress(f * mixed, rho, eps);
    const double a[6] = {r.xx, r.yy, r.zz, r.xy, r.yz, r.zx};
    const double b[6] = {ref.xx, ref.yy, ref.zz, ref.xy, ref.yz, ref.zx};
    for (int k = 0; k < 6; ++k) {
      ASSERT_TRUE(std::isfinite(a[k])) << f << " " << k;
      EXPECT_NEAR(a[k] / f, b[k], 1e-12 * std::abs(ref.xx) + 1e-30) << f << " " << k;
    }
  }
}

// Every array of the store, the energies and the time step are identical for 1 and 2 threads,
// with every option on: non-uniform h, artificial stress, gradient correction, Shepard, cell sort
// on rebuild (a small skin and a fast velocity field: several rebuilds), fixed particles, small
// chunks.
TEST(SphDynamics, SerialEqualsTwoThreadsBitwise) {
  for (const SphKernel kernel : {SphKernel::CubicSpline, SphKernel::WendlandC2}) {
    SCOPED_TRACE(sph_kernel_name(kernel));
    ParticleStore ps0;
    add_block(ps0, 14, 12, 10, 1e-3, 1000.0, 1.3, 0);
    add_block(ps0, 14, 12, 2, 1e-3, 1000.0, 1.3, 1, {0, 0, -2e-3});
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (std::size_t i = 0; i < ps0.size(); ++i) {
      ps0.h[i] *= 1.0 + 0.05 * u(rng);
      if (ps0.material[i] == 0) {
        ps0.vx[i] = 2.0 * u(rng) + 300.0 * ps0.y[i];
        ps0.vy[i] = 2.0 * u(rng);
        ps0.vz[i] = 2.0 * u(rng) - 200.0 * ps0.z[i];
      }
    }
    std::vector<SphMaterial> mats = elastic();
    mats.push_back(mats[0]);
    mats[1].fixed = true;
    SphOptions opt;
    opt.kernel = kernel;
    opt.gradient_correction = true;
    opt.shepard_interval = 4;
    opt.sort_on_rebuild = true;
    opt.skin_ratio = 0.05;
    opt.chunk = 64;
    ParticleStore ps1 = ps0, ps2 = ps0;
    Executor ex1(1), ex2(2);
    SphSystem s1(ps1, mats, opt), s2(ps2, mats, opt);
    s1.initialize(ex1);
    s2.initialize(ex2);
    Stepper r1{s1, ex1}, r2{s2, ex2};
    for (int k = 0; k < 40; ++k) {
      r1.step();
      r2.step();
      ASSERT_EQ(std::memcmp(&r1.dt_prev, &r2.dt_prev, sizeof(double)), 0) << k;
      ASSERT_EQ(std::memcmp(&r1.last, &r2.last, sizeof(SphDiagnostics)), 0) << k;
    }
    EXPECT_GT(s1.neighbours().builds(), 3);
    EXPECT_GT(s1.permutations(), 1);
    EXPECT_EQ(s1.permutations(), s2.permutations());
    const auto a1 = ps1.double_arrays(), a2 = ps2.double_arrays();
    for (std::size_t k = 0; k < a1.size(); ++k) {
      ASSERT_EQ(a1[k]->size(), a2[k]->size());
      EXPECT_EQ(std::memcmp(a1[k]->data(), a2[k]->data(), a1[k]->size() * sizeof(double)), 0)
          << "array " << k;
    }
    EXPECT_EQ(ps1.ext_id, ps2.ext_id);
    EXPECT_GT(r1.last.internal, 0.0);
  }
}

TEST(SphDynamics, NanVelocityNamesTheParticle) {
  ParticleStore ps = free_block();
  Executor ex(2);
  SphSystem sys(ps, elastic(), {});
  sys.initialize(ex);
  Stepper run{sys, ex};
  for (int k = 0; k < 5; ++k) run.step();
  // particle 200's neighbours would all go NaN in the same pass; the message names 200
  ps.vy[200] = std::nan("");
  try {
    run.step();
    FAIL() << "no SolverFailure";
  } catch (const SolverFailure& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("(id " + std::to_string(ps.ext_id[200]) + ","), std::string::npos) << what;
    EXPECT_NE(what.find("velocity"), std::string::npos) << what;
    EXPECT_EQ(e.cycle(), 5);
  }
}

TEST(SphDynamics, BadStateAndInputAreRefused) {
  {  // a non-positive density during the run
    ParticleStore ps = free_block();
    Executor ex(1);
    SphSystem sys(ps, elastic(), {});
    sys.initialize(ex);
    ps.rho[33] = -1.0;
    try {
      sys.compute_forces(ex, 1e-7, 3, 1e-6);
      FAIL() << "no SolverFailure";
    } catch (const SolverFailure& e) {
      EXPECT_NE(std::string(e.what()).find("(id " + std::to_string(ps.ext_id[33]) + ","),
                std::string::npos)
          << e.what();
      EXPECT_NE(std::string(e.what()).find("density"), std::string::npos) << e.what();
    }
  }
  {  // a NaN contact force added by the caller
    ParticleStore ps = free_block();
    Executor ex(1);
    SphSystem sys(ps, elastic(), {});
    sys.initialize(ex);
    sys.compute_forces(ex, 0.0);
    ps.fz[7] = std::nan("");
    EXPECT_THROW(sys.integrate(ex, 0.0, 1e-7), SolverFailure);
  }
  {  // input errors
    ParticleStore ps = free_block();
    ps.mass[12] = 0.0;
    Executor ex(1);
    SphSystem sys(ps, elastic(), {});
    try {
      sys.initialize(ex);
      FAIL() << "no InputError";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("id " + std::to_string(ps.ext_id[12])),
                std::string::npos);
    }
    ps.mass[12] = ps.mass[11];
    ps.material[5] = 3;
    EXPECT_THROW(sys.initialize(ex), InputError);
    ps.material[5] = 0;
    std::vector<SphMaterial> bad = elastic();
    bad[0].bulk_modulus = -1.0;
    SphSystem sys2(ps, bad, {});
    EXPECT_THROW(sys2.initialize(ex), InputError);
    SphOptions o;
    o.cfl = 0.0;
    EXPECT_THROW({ SphSystem s3(ps, elastic(), o); }, InputError);
  }
}

// Tait and linear pressures and sound speeds against their formulas.
TEST(SphDynamics, EquationsOfState) {
  SphMaterialConst lin{2.25e6, 0.0, 7.0, SphEos::Linear};
  EXPECT_DOUBLE_EQ(sph_pressure(lin, 1010.0, 1000.0), 2.25e6 * 10.0);
  EXPECT_DOUBLE_EQ(sph_sound_speed(lin, 1010.0, 1000.0), 1500.0);
  SphMaterialConst tait{2.25e6, 0.0, 7.0, SphEos::Tait};
  const double b = 1000.0 * 2.25e6 / 7.0;
  EXPECT_NEAR(sph_pressure(tait, 1010.0, 1000.0), b * (std::pow(1.01, 7.0) - 1.0), 1e-6);
  EXPECT_NEAR(sph_sound_speed(tait, 1010.0, 1000.0), 1500.0 * std::pow(1.01, 3.0), 1e-9);
  SphMaterialConst solid{1e6, 3e5, 7.0, SphEos::Linear};
  EXPECT_NEAR(sph_sound_speed(solid, 1000.0, 1000.0), std::sqrt(1e6 + 4.0 / 3.0 * 3e5 / 1000.0),
              1e-12);
  EXPECT_NEAR(SphMaterial::from_young(1000.0, 0.05e6, 0.45).wave_speed(),
              std::sqrt((0.05e6 / (3 * 0.1) + 4.0 / 3.0 * 0.05e6 / 2.9) / 1000.0), 1e-9);
}

}  // namespace
}  // namespace blunt
