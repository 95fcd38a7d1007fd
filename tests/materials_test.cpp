// Every material in the hex kernel and the solver: objectivity under rigid rotation, Prony
// relaxation at fixed strain, scalar and SIMD passes, serial and threaded runs, energy balance of
// the total-Lagrangian hyperelastic element.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/executor.hpp"
#include "engine/passes.hpp"
#include "engine/solver.hpp"
#include "io/materials.hpp"
#include "test_util.hpp"
#include "kernels/eigen_sym3.hpp"
#include "kernels/hex8_element.hpp"
#include "scenes/block.hpp"

namespace blunt {
namespace {

using test::same_bits;

// The library's Table 2 materials (scenes/materials/library.toml).
const MaterialParams& library(const std::string& name) {
  return test::library_material(name).params;
}

// The organ gel with the given relaxation times.
ViscoOgdenParams gel(double tau0, double tau1) {
  ViscoOgdenParams v = std::get<ViscoOgdenParams>(library("sebs_organ_gel"));
  v.prony.tau[0] = tau0;
  v.prony.tau[1] = tau1;
  return v;
}

std::vector<MaterialParams> all_materials() {
  return {library("elastomer_cartilage"), library("resin_bone"), library("vinyl_skin"),
          library("sebs_organ_gel")};
}

const char* name_of(const MaterialParams& m) {
  static const char* const names[] = {"elastic", "johnson_cook", "ogden", "visco_ogden"};
  return names[m.index()];
}

// One element driven through prescribed nodal positions x(t) = R(t) U X.
struct OneElement {
  double x0[8], y0[8], z0[8];
  HexState<double> st{};
  std::vector<double> ms_values;
};

template <class Mat>
Sym6<double> drive(const Mat& mat, OneElement& el, const Mat3<double>& u_start,
                   const Mat3<double>& u_end, double angle_start, double angle_end, int steps,
                   double dt) {
  using MS = MaterialState<Mat, double>;
  MS ms{};
  if constexpr (MS::kCount > 0)
    for (int i = 0; i < MS::kCount; ++i) ms.v[i] = el.ms_values[static_cast<std::size_t>(i)];
  HexControl ctl;
  ctl.dt = dt;
  ctl.hourglass = {0.0, 0.0};
  ctl.bulk = {0.0, 0.0};
  auto place = [&](double s, double* x, double* y, double* z) {
    Mat3<double> u;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        u.a[i][j] = u_start.a[i][j] + s * (u_end.a[i][j] - u_start.a[i][j]);
    const double th = angle_start + s * (angle_end - angle_start);
    const double c = std::cos(th), sn = std::sin(th);
    for (int a = 0; a < 8; ++a) {
      const Vec3<double> p = mul(u, Vec3<double>{el.x0[a], el.y0[a], el.z0[a]});
      x[a] = c * p.x - sn * p.y;  // rotation about z
      y[a] = sn * p.x + c * p.y;
      z[a] = p.z;
    }
  };
  HexOutput<double> out;
  for (int n = 1; n <= steps; ++n) {
    double xa[8], ya[8], za[8], xb[8], yb[8], zb[8], vx[8], vy[8], vz[8], xm[8], ym[8], zm[8];
    place(static_cast<double>(n - 1) / steps, xa, ya, za);
    place(static_cast<double>(n) / steps, xb, yb, zb);
    for (int a = 0; a < 8; ++a) {  // velocities over the step
      vx[a] = (xb[a] - xa[a]) / dt;
      vy[a] = (yb[a] - ya[a]) / dt;
      vz[a] = (zb[a] - za[a]) / dt;
      xm[a] = 0.5 * (xa[a] + xb[a]);
      ym[a] = 0.5 * (ya[a] + yb[a]);
      zm[a] = 0.5 * (za[a] + zb[a]);
    }
    // Rate forms see the step's mid-point configuration, where the chord velocity of a rigid
    // rotation has D = 0 exactly (Hughes & Winget 1980); total forms the end configuration.
    if constexpr (MS::kUsesF)
      hex8_update(xb, yb, zb, vx, vy, vz, 1.0, mat, ctl, el.st, ms, out);
    else
      hex8_update(xm, ym, zm, vx, vy, vz, 1.0, mat, ctl, el.st, ms, out);
  }
  if constexpr (MS::kCount > 0)
    for (int i = 0; i < MS::kCount; ++i) el.ms_values[static_cast<std::size_t>(i)] = ms.v[i];
  return el.st.sig;
}

template <class Mat>
OneElement make_element(const Mat& mat) {
  OneElement el;
  const double px[8] = {0, 1, 1, 0, 0, 1, 1, 0}, py[8] = {0, 0, 1, 1, 0, 0, 1, 1},
               pz[8] = {0, 0, 0, 0, 1, 1, 1, 1};
  for (int a = 0; a < 8; ++a) {  // a 10 mm element, slightly skewed
    el.x0[a] = 0.01 * px[a] + 0.001 * pz[a];
    el.y0[a] = 0.01 * py[a];
    el.z0[a] = 0.01 * pz[a];
  }
  HexGeometry<double> g0;
  hex_geometry(el.x0, el.y0, el.z0, g0);
  using MS = MaterialState<Mat, double>;
  el.ms_values.assign(static_cast<std::size_t>(std::max(MS::kCount, 1)), 0.0);
  MS::initial(mat, g0, el.ms_values.data());
  return el;
}

void invariants(const Sym6<double>& s, double out[3]) {
  double e0, e1, e2;
  sym3_eigenvalues(s, e0, e1, e2);
  out[0] = e0;
  out[1] = e1;
  out[2] = e2;
}

// A stretched (and sheared) element, then rotated rigidly by 90 degrees: the principal stresses
// stay. Hyperelastic (total) stresses: to round-off; rate forms (Hughes-Winget rotation):
// to the error of the rotation increments, O(dtheta^2).
TEST(Objectivity, RigidRotationKeepsPrincipalStresses) {
  for (const MaterialParams& mp : all_materials()) {
    std::visit(
        [&](const auto& mat) {
          OneElement el = make_element(mat);
          Mat3<double> id{}, u{};
          for (int i = 0; i < 3; ++i) id.a[i][i] = 1.0;
          u = id;
          u.a[0][0] = 1.004;  // small enough to stay elastic in the resin
          u.a[1][1] = 0.998;
          u.a[0][1] = 0.001;
          const double dt = 1e-6;
          const Sym6<double> s0 = drive(mat, el, id, u, 0.0, 0.0, 200, dt);
          double a[3], b[3];
          invariants(s0, a);
          const Sym6<double> s1 = drive(mat, el, u, u, 0.0, 0.5 * M_PI, 2000, dt);
          invariants(s1, b);
          const double scale = std::abs(a[0]) + std::abs(a[2]);
          ASSERT_GT(scale, 1e3) << name_of(mp);
          // the visco gel relaxes meanwhile: compare with the same history without rotation
          if constexpr (std::is_same_v<std::decay_t<decltype(mat)>, ViscoOgdenParams>) {
            OneElement ref = make_element(mat);
            drive(mat, ref, id, u, 0.0, 0.0, 200, dt);
            invariants(drive(mat, ref, u, u, 0.0, 0.0, 2000, dt), a);
          }
          using M = std::decay_t<decltype(mat)>;  // hyperelastic without rotated history
          const bool total = std::is_same_v<M, OgdenParams>;
          for (int i = 0; i < 3; ++i)
            EXPECT_NEAR(b[i], a[i], (total ? 1e-9 : 1e-5) * scale) << name_of(mp) << " " << i;
        },
        mp);
  }
}

// Held at a fixed stretch after a fast ramp, the gel's deviatoric stress relaxes as the Prony
// series: s(t) = s_e (g_inf + sum g_i exp(-t / tau_i) * ramp correction); the ratio of two times
// after the ramp is independent of the ramp's own relaxation term by term.
TEST(ViscoOgden, RelaxesAtFixedStrainAsThePronySeries) {
  const ViscoOgdenParams mat = gel(2e-3, 20e-3);
  OneElement el = make_element(mat);
  Mat3<double> id{}, u{};
  for (int i = 0; i < 3; ++i) id.a[i][i] = 1.0;
  u = id;
  u.a[0][1] = 0.05;  // simple shear 5 %
  const double dt = 1e-6;
  const int ramp = 50;  // 50 us ramp, short against tau
  const Sym6<double> s_ramp = drive(mat, el, id, u, 0.0, 0.0, ramp, dt);
  // the elastic shear stress at that strain
  OneElement el_e = make_element(mat.ogden);
  const double tau_e = drive(mat.ogden, el_e, id, u, 0.0, 0.0, ramp, dt).xy;
  // h_i after a linear ramp of duration T: g_i (1 - e^-x)/x with x = T / tau_i
  const double t_r = ramp * dt;
  double expect0 = mat.prony.g_inf();
  for (int i = 0; i < 2; ++i) {
    const double x = t_r / mat.prony.tau[i];
    expect0 += mat.prony.g[i] * -std::expm1(-x) / x;
  }
  EXPECT_NEAR(s_ramp.xy / tau_e, expect0, 1e-5);  // s_e is not linear in time in the ramp
  // hold: 40 ms in 2000 steps of 20 us
  const Sym6<double> s_hold = drive(mat, el, u, u, 0.0, 0.0, 2000, 20e-6);
  double expect1 = mat.prony.g_inf();
  for (int i = 0; i < 2; ++i) {
    const double x = t_r / mat.prony.tau[i];
    expect1 += mat.prony.g[i] * -std::expm1(-x) / x * std::exp(-0.04 / mat.prony.tau[i]);
  }
  EXPECT_NEAR(s_hold.xy / tau_e, expect1, 1e-5);
  EXPECT_LT(s_hold.xy, 0.5 * s_ramp.xy);  // it did relax
}

// ---- on a model ----

Model block_of(const MaterialParams& mat, const std::array<int, 3>& div, HourglassParams hg) {
  ModelBuilder b;
  HexControl ctl;
  ctl.hourglass = hg;
  const int p = b.add_part("block", name_of(mat), mat, ctl);
  add_block(b, p, {0.0, 0.0, 0.0}, {0.01 * div[0], 0.01 * div[1], 0.01 * div[2]}, div);
  Model m = b.build();
  for (std::size_t i = 0; i < m.num_nodes(); ++i) {
    const double x = m.nodes.x[i], y = m.nodes.y[i], z = m.nodes.z[i];
    m.nodes.vx[i] = 0.5 + 20.0 * y * z;
    m.nodes.vy[i] = 0.3 * std::sin(30.0 * x);
    m.nodes.vz[i] = -10.0 * x * y;
  }
  return m;
}

// The SIMD pass equals the scalar pass for every material over several cycles of a deforming
// block (9 x 7 x 5: full lanes and a remainder). Elastic: to 2 ulp. Materials with pow, exp, log,
// acos or cos: to 1e-10 relative, since those come from different libraries in the two paths.
TEST(ScalarSimd, HexPassEveryMaterial) {
  for (const MaterialParams& mp : all_materials()) {
    Model a = block_of(mp, {9, 7, 5}, {0.05, 0.05});
    Model b = block_of(mp, {9, 7, 5}, {0.05, 0.05});
    for (int cycle = 0; cycle < 5; ++cycle) {
      for (std::size_t c = 0; c < a.hex_chunks.size(); ++c) {
        HexChunkResult ra, rb;
        hex_force_chunk(a, a.hex_chunks[c], 1e-6, ra, true);
        hex_force_chunk(b, b.hex_chunks[c], 1e-6, rb, false);
      }
      double fmax = 0.0;
      for (double f : b.cfx) fmax = std::max(fmax, std::abs(f));
      ASSERT_GT(fmax, 0.0);
      const bool exact = std::holds_alternative<ElasticParams>(mp);
      for (std::size_t i = 0; i < a.cfx.size(); ++i) {
        if (exact) {
          ASSERT_EQ(a.cfx[i], b.cfx[i]) << name_of(mp) << " corner " << i;
        } else {
          ASSERT_NEAR(a.cfx[i], b.cfx[i], 1e-10 * fmax) << name_of(mp) << " corner " << i;
          ASSERT_NEAR(a.cfz[i], b.cfz[i], 1e-10 * fmax) << name_of(mp) << " corner " << i;
        }
      }
      for (Model* m : {&a, &b})  // move the nodes a little: the next pass sees a new state
        for (std::size_t i = 0; i < m->num_nodes(); ++i) {
          m->nodes.x[i] += 1e-6 * m->nodes.vx[i];
          m->nodes.y[i] += 1e-6 * m->nodes.vy[i];
          m->nodes.z[i] += 1e-6 * m->nodes.vz[i];
        }
    }
  }
}

// Serial and two threads give identical bits for every material; the free block conserves
// energy (no prescribed motion, hourglass energy counted) to 1e-3 of its kinetic energy. (This
// test found the time-step limit of near-incompressible parts: kernels/bulk_viscosity.hpp.)
TEST(MaterialsSolver, SerialEqualsThreadsAndEnergyIsConserved) {
  for (const MaterialParams& mp : all_materials()) {
    Model m1 = block_of(mp, {20, 10, 8}, {0.0, 0.05});
    Model m2 = block_of(mp, {20, 10, 8}, {0.0, 0.05});
    Executor e1(1), e2(2);
    SolverOptions opt;
    opt.t_end = 1.0;
    opt.max_cycles = 300;
    Solver s1(m1, e1, opt), s2(m2, e2, opt);
    s1.step();
    s2.step();
    const EnergyBalance first = s1.energy();
    for (int c = 0; c < 300; ++c) {
      s1.step();
      s2.step();
    }
    EXPECT_TRUE(same_bits(m1.nodes.x, m2.nodes.x)) << name_of(mp);
    EXPECT_TRUE(same_bits(m1.nodes.vz, m2.nodes.vz)) << name_of(mp);
    EXPECT_TRUE(same_bits(m1.groups[0].sig[3], m2.groups[0].sig[3])) << name_of(mp);
    const EnergyBalance last = s1.energy();
    EXPECT_GT(last.internal, 1e-3 * first.kinetic) << name_of(mp);  // it deformed
    // (the gel's dissipated work is part of its internal energy, so it balances too)
    EXPECT_LT(std::abs(last.error), 1e-3 * first.kinetic) << name_of(mp);
  }
}

// part_energies: two parts (a deformable hyperelastic block beside an elastic one) set moving
// with a twisting, bending field; each part's sums add up to the energy balance's totals, and
// the hourglass modes of both take energy.
TEST(MaterialsSolver, PartEnergiesAddUpToTheBalance) {
  ModelBuilder b;
  HexControl ctl;
  ctl.hourglass = {0.0, 0.1};
  const int pa = b.add_part("skin_block", "vinyl_skin", library("vinyl_skin"), ctl);
  const int pb = b.add_part("cartilage_block", "elastomer_cartilage",
                            library("elastomer_cartilage"), ctl);
  add_block(b, pa, {0.0, 0.0, 0.0}, {0.08, 0.04, 0.03}, {8, 4, 3});
  add_block(b, pb, {0.1, 0.0, 0.0}, {0.06, 0.04, 0.03}, {6, 4, 3});
  Model m = b.build();
  for (std::size_t i = 0; i < m.num_nodes(); ++i) {
    const double x = m.nodes.x[i], y = m.nodes.y[i], z = m.nodes.z[i];
    m.nodes.vx[i] = 20.0 * y * z;
    m.nodes.vy[i] = 0.3 * std::sin(30.0 * x);
    m.nodes.vz[i] = -10.0 * x * y;
  }
  Executor ex(2);
  SolverOptions opt;
  opt.t_end = 1.0;
  opt.max_cycles = 200;
  Solver s(m, ex, opt);
  for (int c = 0; c < 200; ++c) s.step();
  const EnergyBalance e = s.energy();
  const std::vector<PartEnergy> parts = part_energies(m);
  ASSERT_EQ(parts.size(), 2u);
  EXPECT_EQ(parts[0].name, "skin_block");
  EXPECT_EQ(parts[1].name, "cartilage_block");
  EXPECT_EQ(parts[0].elements, 96u);
  EXPECT_EQ(parts[1].elements, 72u);
  for (const PartEnergy& p : parts) {
    EXPECT_GT(p.internal, 0.0) << p.name;
    EXPECT_GT(p.hourglass, 0.0) << p.name;
  }
  EXPECT_NEAR(parts[0].internal + parts[1].internal, e.internal, 1e-12 * e.internal);
  EXPECT_NEAR(parts[0].hourglass + parts[1].hourglass, e.hourglass, 1e-12 * e.hourglass);
}

}  // namespace
}  // namespace blunt
