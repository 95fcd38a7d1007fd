// Johnson-Cook kernel (issue 3 groundwork): flow stress against the table of verification.md,
// the radial return lands on the yield surface, the rate and thermal terms, scalar vs SIMD.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "engine/simd.hpp"
#include "kernels/materials/johnson_cook.hpp"

namespace blunt {
namespace {

// OFHC copper, Johnson & Cook (1983), as in verification.md.
JohnsonCookParams copper() {
  JohnsonCookParams p;
  p.density = 8960.0;
  const double e = 124e9, nu = 0.34;
  p.shear = e / (2.0 * (1.0 + nu));
  p.bulk = e / (3.0 * (1.0 - 2.0 * nu));
  p.a = 90e6;
  p.b = 292e6;
  p.n = 0.31;
  p.c = 0.025;
  p.m = 1.09;
  p.rate0 = 1.0;
  p.t_room = 293.0;
  p.t_melt = 1356.0;
  p.cv = 383.0;
  p.beta = 0.9;
  p.thermal = true;
  return p;
}

TEST(JohnsonCook, FlowStressTableOfVerificationMd) {
  const JohnsonCookParams p = copper();
  struct Row {
    double eps_p, rate, temp, sig_mpa;
  };
  const Row rows[] = {{0.0, 1.0, 293.0, 90.00},
                      {0.1, 1.0, 293.0, 233.02},
                      {0.5, 1.0, 293.0, 325.54},
                      {1.0, 1000.0, 293.0, 447.97},
                      {0.5, 10000.0, 600.0, 297.06}};
  for (const Row& r : rows)  // the table gives two decimals
    EXPECT_NEAR(jc_flow_stress(p, r.eps_p, r.rate, r.temp) / 1e6, r.sig_mpa, 0.006)
        << "eps_p " << r.eps_p << " rate " << r.rate << " T " << r.temp;
}

TEST(JohnsonCook, RateTermRaisesFlowStressByCLnRate) {
  const JohnsonCookParams p = copper();
  for (double eps_p : {0.0, 0.2, 1.0}) {
    const double base = jc_flow_stress(p, eps_p, 1.0, 293.0);
    for (double rate : {10.0, 1e3, 1e5})
      EXPECT_NEAR(jc_flow_stress(p, eps_p, rate, 293.0) / base, 1.0 + p.c * std::log(rate), 1e-14);
    // below the reference rate the factor is clipped at 1
    EXPECT_EQ(jc_flow_stress(p, eps_p, 1e-3, 293.0), base);
  }
  // thermal softening: at the melting point the flow stress vanishes
  EXPECT_NEAR(jc_flow_stress(p, 0.3, 1.0, 1356.0), 0.0, 1e-6);
}

// After the return a yielding state is on the yield surface, an elastic one is unchanged, and
// the plastic work heats the material as beta sig_y d_eps / (rho cv).
TEST(JohnsonCook, RadialReturnLandsOnYieldSurface) {
  const JohnsonCookParams p = copper();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int plastic = 0, elastic = 0;
  for (int i = 0; i < 200; ++i) {
    const double amp = 400e6 * std::abs(u(rng)) + 1e6;
    Sym6<double> trial{amp * u(rng),       amp * u(rng),       amp * u(rng),
                       amp * u(rng) * 0.5, amp * u(rng) * 0.5, amp * u(rng) * 0.5};
    double eps_p = 0.3 * std::abs(u(rng));
    double temp = 293.0 + 200.0 * std::abs(u(rng));
    const double rate = std::pow(10.0, 4.0 * std::abs(u(rng)));
    const double eps0 = eps_p, t0 = temp;
    const double sy0 = jc_flow_stress(p, eps0, rate, t0);
    const Sym6<double> s = jc_radial_return(p, trial, eps_p, rate, temp);
    const double q_trial = std::sqrt(von_mises_sq(trial));
    const double q_new = std::sqrt(von_mises_sq(s));
    EXPECT_NEAR(trace(s), trace(trial), 1e-9 * amp);  // pressure untouched
    if (q_trial <= sy0) {
      ++elastic;
      EXPECT_EQ(eps_p, eps0);
      EXPECT_EQ(temp, t0);
      EXPECT_NEAR(s.xy, trial.xy, 1e-9 * amp);
    } else {
      ++plastic;
      EXPECT_GT(eps_p, eps0);
      // consistency: q_new = sig_y(eps_p_new) at the temperature of the start of the step
      EXPECT_NEAR(q_new, jc_flow_stress(p, eps_p, rate, t0), 1e-9 * q_new) << "case " << i;
      // the return is radial: q_trial - q_new = 3 G d_eps
      EXPECT_NEAR(q_trial - q_new, 3.0 * p.shear * (eps_p - eps0), 1e-9 * q_trial);
      EXPECT_NEAR(temp - t0, p.beta * q_new * (eps_p - eps0) / (p.density * p.cv),
                  1e-9 * (temp - t0) + 1e-12);
    }
  }
  EXPECT_GT(plastic, 20);
  EXPECT_GT(elastic, 20);
}

// The small increments of explicit steps (plastic strain steps of 1e-9 to 1e-5 of eps_p) take
// the series path of the return; it must land on the exact yield surface as the general path
// does, and agree with a return computed from a state where the series is not taken.
TEST(JohnsonCook, SmallIncrementsLandOnTheExactYieldSurface) {
  JohnsonCookParams p = copper();
  p.thermal = false;
  for (double eps0 : {1e-3, 0.05, 0.3})
    for (double rel : {1e-9, 1e-7, 1e-5}) {
      // a uniaxial trial stress just above yield: 3 G d = q_trial - sig_y(eps0 + d)
      const double sy = jc_flow_stress(p, eps0, 1.0, 293.0);
      double slope, h;
      jc_hardening(p, eps0, h, slope);
      const double q_trial = sy + (3.0 * p.shear + slope) * rel * eps0;
      const Sym6<double> trial{q_trial, 0, 0, 0, 0, 0};
      double eps = eps0, temp = 293.0;
      const Sym6<double> s = jc_radial_return(p, trial, eps, 1.0, temp);
      const double q_new = std::sqrt(von_mises_sq(s));
      EXPECT_NEAR(q_new, jc_flow_stress(p, eps, 1.0, 293.0), 1e-12 * q_new)
          << eps0 << " " << rel;
      EXPECT_NEAR((eps - eps0) / (rel * eps0), 1.0, 1e-3) << eps0 << " " << rel;
    }
}

TEST(JohnsonCook, FailureStrainFlagsErosion) {
  JohnsonCookParams p = copper();
  p.eps_fail = 0.5;
  EXPECT_EQ(jc_failed(p, 0.49), 0.0);
  EXPECT_EQ(jc_failed(p, 0.5), 1.0);
}

// An element strained past its failure strain erodes in that step and then keeps the plastic
// strain and temperature it failed with, however much it is strained further; it carries no
// stress. (The test fails without the freeze: the dead element's return from zero stress goes on
// adding plastic strain, 0.15 per step here.)
TEST(JohnsonCook, ErodedElementKeepsItsFailureState) {
  JohnsonCookParams p = copper();
  p.eps_fail = 0.3;
  MaterialState<JohnsonCookParams, double> ms;
  ms.v[0] = 0.0;
  ms.v[1] = 1.0;
  ms.v[2] = p.t_room;
  const double dt = 1e-6;
  const Sym6<double> d{1.5e5, -0.75e5, -0.75e5, 0.0, 0.0, 0.0};  // 0.15 strain per step, 1/s
  Sym6<double> sig{0, 0, 0, 0, 0, 0};
  int steps = 0;
  while (ms.v[1] > 0.0 && steps < 100) {
    sig = material_update(p, sig, d, dt, ms);
    ++steps;
  }
  ASSERT_EQ(ms.v[1], 0.0);
  ASSERT_LT(steps, 10);
  const double eps_fail = ms.v[0], temp_fail = ms.v[2];
  EXPECT_GE(eps_fail, p.eps_fail);
  EXPECT_GT(temp_fail, p.t_room);  // it heated while it yielded
  for (int k = 0; k < 20; ++k) {
    sig = material_update(p, sig, d, dt, ms);
    EXPECT_EQ(ms.v[0], eps_fail);
    EXPECT_EQ(ms.v[2], temp_fail);
    EXPECT_EQ(ms.v[1], 0.0);
    EXPECT_EQ(sig.xx, 0.0);
  }
}

// Scalar and SIMD lanes agree; pow and log come from different libraries in the two paths, so
// the comparison is relative (about 1 ulp each), not bitwise.
TEST(JohnsonCook, ScalarMatchesSimd) {
  using simd::Batch;
  constexpr std::size_t w = simd::kLanes;
  const JohnsonCookParams p = copper();
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  alignas(64) double sg[6][w], ep[w], rt[w], tp[w];
  for (std::size_t l = 0; l < w; ++l) {
    for (auto& c : sg) c[l] = 300e6 * u(rng);
    ep[l] = l % 3 == 0 ? 0.0 : 0.5 * std::abs(u(rng));  // includes eps_p = 0 lanes
    rt[l] = std::pow(10.0, 3.0 * std::abs(u(rng)));
    tp[l] = 293.0 + 300.0 * std::abs(u(rng));
  }
  Sym6<Batch> tb{simd::load_as<Batch>(sg[0]), simd::load_as<Batch>(sg[1]),
                 simd::load_as<Batch>(sg[2]), simd::load_as<Batch>(sg[3]),
                 simd::load_as<Batch>(sg[4]), simd::load_as<Batch>(sg[5])};
  Batch epb = simd::load_as<Batch>(ep), tpb = simd::load_as<Batch>(tp);
  const Batch rtb = simd::load_as<Batch>(rt);
  const Batch syb = jc_flow_stress(p, epb, rtb, tpb);
  const Sym6<Batch> sb = jc_radial_return(p, tb, epb, rtb, tpb);
  alignas(64) double out_sy[w], out_xx[w], out_ep[w], out_tp[w];
  simd::store(out_sy, syb);
  simd::store(out_xx, sb.xx);
  simd::store(out_ep, epb);
  simd::store(out_tp, tpb);
  for (std::size_t l = 0; l < w; ++l) {
    double e = ep[l], t = tp[l];
    const double sy = jc_flow_stress(p, e, rt[l], t);
    const Sym6<double> s = jc_radial_return(
        p, Sym6<double>{sg[0][l], sg[1][l], sg[2][l], sg[3][l], sg[4][l], sg[5][l]}, e, rt[l], t);
    EXPECT_NEAR(out_sy[l], sy, 1e-13 * sy) << "lane " << l;
    EXPECT_NEAR(out_xx[l], s.xx, 1e-12 * 300e6) << "lane " << l;
    EXPECT_NEAR(out_ep[l], e, 1e-12 * (e + 1e-12)) << "lane " << l;
    EXPECT_NEAR(out_tp[l], t, 1e-12 * t) << "lane " << l;
  }
}

}  // namespace
}  // namespace blunt

// ---- Johnson-Cook in the solver (scenes/jc_tension.toml) ----

#include "io/run.hpp"
#include "io/scene_reader.hpp"
#include "test_util.hpp"

namespace blunt {
namespace {

using test::history_column;

// Uniaxial true stress of the elastic-plastic material at true strain eps (A, B, n, E).
double jc_uniaxial(double eps, double a, double b, double n, double e) {
  if (e * eps <= a) return e * eps;
  double sig = a;
  for (int i = 0; i < 100; ++i) sig = a + b * std::pow(std::max(eps - sig / e, 0.0), n);
  return sig;
}

TEST(JohnsonCookSolver, UniaxialTensionFollowsClosedForm) {
  const SceneSpec spec = read_scene_file(std::string(BLUNT_SOURCE_DIR) + "/scenes/jc_tension.toml");
  BuiltScene b = build_scene(spec);
  RunConfig cfg;
  cfg.threads = 2;
  const RunResult r = run_model(b, cfg);
  ASSERT_FALSE(r.failed) << r.failure;
  const auto ux = history_column(r.histories, "x1.ux");
  const auto sxx = history_column(r.histories, "all.sxx");
  const auto syy = history_column(r.histories, "all.syy");
  int checked = 0;
  for (std::size_t i = 0; i < ux.size(); ++i) {
    const double eps = std::log(1.0 + ux[i] / 0.01);
    if (eps < 0.02) continue;  // past the end of the velocity ramp and its transient
    const double ref = jc_uniaxial(eps, 90e6, 292e6, 0.31, 124e9);
    EXPECT_NEAR(sxx[i], ref, 0.02 * ref) << "true strain " << eps;
    EXPECT_NEAR(syy[i], 0.0, 0.02 * ref) << "uniaxial stress";
    ++checked;
  }
  EXPECT_GT(checked, 50);
  EXPECT_LT(std::abs(r.final_energy.relative_error), 0.01);
  EXPECT_EQ(r.final_energy.num_eroded, 0);
}

// With a failure strain of 0.05 elements erode on the way to a strain of 0.09: the run goes on
// past them (an eroded element may distort freely), the eroded count only grows, the eroded
// elements' internal energy is reported, and the energy balance still closes.
TEST(JohnsonCookSolver, ErosionRemovesElementsAndKeepsTheBalance) {
  SceneSpec spec = read_scene_file(std::string(BLUNT_SOURCE_DIR) + "/scenes/jc_tension.toml");
  ASSERT_EQ(spec.materials[0].model, "johnson_cook");
  std::get<JohnsonCookParams>(spec.materials[0].params).eps_fail = 0.05;
  BuiltScene b = build_scene(spec);
  RunConfig cfg;
  const RunResult r = run_model(b, cfg);
  ASSERT_FALSE(r.failed) << r.failure;
  const auto eroded = history_column(r.histories, "eroded");
  const auto e_eroded = history_column(r.histories, "E_eroded");
  EXPECT_EQ(eroded.front(), 0.0);
  EXPECT_GE(eroded.back(), 1.0);
  for (std::size_t i = 1; i < eroded.size(); ++i) EXPECT_GE(eroded[i], eroded[i - 1]);
  EXPECT_GT(e_eroded.back(), 0.0);
  EXPECT_LT(e_eroded.back(), r.final_energy.internal + 1e-12);
  EXPECT_EQ(r.final_energy.num_eroded, static_cast<std::int64_t>(eroded.back()));
  // the eroded elements hold no stress
  const HexGroup& g = b.model.groups[0];
  for (std::size_t e = 0; e < g.num_elem; ++e)
    if (g.state(g.alive_state, e) == 0.0) {
      EXPECT_EQ(g.sig[0][e], 0.0);
      EXPECT_GE(g.state(0, e), 0.05);
    }
  std::printf("eroded %g of 8, E_eroded %.4g J, balance error %.3g %%\n", eroded.back(),
              e_eroded.back(), 100.0 * r.final_energy.relative_error);
  EXPECT_LT(std::abs(r.final_energy.relative_error), 0.02);
}

}  // namespace
}  // namespace blunt
