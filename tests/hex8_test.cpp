// Kernel identities of the one-point hexahedron (design.md Sec. 8, first row).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "kernels/hex8.hpp"
#include "kernels/hex8_element.hpp"
#include "kernels/hourglass.hpp"
#include "kernels/jaumann.hpp"
#include "test_util.hpp"

namespace blunt {
namespace {

using test::kEta;
using test::kXi;
using test::kZeta;

// Reference volume: 3x3x3 Gauss quadrature of det J (exact for the trilinear map).
double gauss_volume(const double* x, const double* y, const double* z) {
  const double gp[3] = {-std::sqrt(0.6), 0.0, std::sqrt(0.6)};
  const double gw[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
  double v = 0.0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) {
        Eigen::Matrix3d jac = Eigen::Matrix3d::Zero();
        for (int a = 0; a < 8; ++a) {
          const double dn[3] = {0.125 * kXi[a] * (1 + kEta[a] * gp[j]) * (1 + kZeta[a] * gp[k]),
                                0.125 * kEta[a] * (1 + kXi[a] * gp[i]) * (1 + kZeta[a] * gp[k]),
                                0.125 * kZeta[a] * (1 + kXi[a] * gp[i]) * (1 + kEta[a] * gp[j])};
          const double p[3] = {x[a], y[a], z[a]};
          for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) jac(r, c) += p[r] * dn[c];
        }
        v += gw[i] * gw[j] * gw[k] * jac.determinant();
      }
  return v;
}

TEST(Hex8, GradientColumnsSumToZero) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    double x[8], y[8], z[8], bx[8], by[8], bz[8];
    test::distorted_hex(seed, 0.2, x, y, z);
    HexGeometry<double> g;
    hex_geometry(x, y, z, g);
    hex_gradient(g, bx, by, bz);
    double s[3] = {0, 0, 0}, scale = 0;
    for (int a = 0; a < 8; ++a) {
      s[0] += bx[a];
      s[1] += by[a];
      s[2] += bz[a];
      scale = std::max(scale, std::abs(bx[a]));
    }
    for (double v : s) EXPECT_LE(std::abs(v), 1e-14 * scale);
  }
}

TEST(Hex8, ExactVolumeOfDistortedHex) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    double x[8], y[8], z[8];
    test::distorted_hex(seed, 0.25, x, y, z);
    HexGeometry<double> g;
    hex_geometry(x, y, z, g);
    const double ref = gauss_volume(x, y, z);
    EXPECT_NEAR(g.volume, ref, 1e-13 * ref) << "seed " << seed;
  }
  // a parallelepiped: |det| of its edge vectors
  const double ax[3] = {2.0, 0.1, 0.3}, ay[3] = {0.4, 1.5, -0.2}, az[3] = {0.1, 0.2, 1.1};
  double x[8], y[8], z[8];
  for (int a = 0; a < 8; ++a) {
    const double s = 0.5 * (1 + kXi[a]), t = 0.5 * (1 + kEta[a]), u = 0.5 * (1 + kZeta[a]);
    x[a] = s * ax[0] + t * ay[0] + u * az[0];
    y[a] = s * ax[1] + t * ay[1] + u * az[1];
    z[a] = s * ax[2] + t * ay[2] + u * az[2];
  }
  HexGeometry<double> g;
  hex_geometry(x, y, z, g);
  Eigen::Matrix3d m;
  m << ax[0], ay[0], az[0], ax[1], ay[1], az[1], ax[2], ay[2], az[2];
  EXPECT_NEAR(g.volume, m.determinant(), 1e-14);
}

// B_a = dV/dx_a: compare with central finite differences of the exact volume.
TEST(Hex8, GradientIsVolumeDerivative) {
  double x[8], y[8], z[8], bx[8], by[8], bz[8];
  test::distorted_hex(7, 0.2, x, y, z);
  HexGeometry<double> g;
  hex_geometry(x, y, z, g);
  hex_gradient(g, bx, by, bz);
  const double h = 1e-6;
  for (int a = 0; a < 8; ++a) {
    double* c[3] = {x, y, z};
    const double* b[3] = {bx, by, bz};
    for (int d = 0; d < 3; ++d) {
      const double keep = c[d][a];
      c[d][a] = keep + h;
      HexGeometry<double> gp;
      hex_geometry(x, y, z, gp);
      c[d][a] = keep - h;
      HexGeometry<double> gm;
      hex_geometry(x, y, z, gm);
      c[d][a] = keep;
      EXPECT_NEAR((gp.volume - gm.volume) / (2 * h), b[d][a], 1e-8) << "node " << a << " dir " << d;
    }
  }
}

// sum_a B_a x_a^T = V I (a linear field is reproduced exactly).
TEST(Hex8, GradientReproducesLinearFields) {
  double x[8], y[8], z[8], bx[8], by[8], bz[8];
  test::distorted_hex(3, 0.2, x, y, z);
  HexGeometry<double> g;
  hex_geometry(x, y, z, g);
  hex_gradient(g, bx, by, bz);
  const double* p[3] = {x, y, z};
  const double* b[3] = {bx, by, bz};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double s = 0;
      for (int a = 0; a < 8; ++a) s += b[j][a] * p[i][a];
      EXPECT_NEAR(s, i == j ? g.volume : 0.0, 1e-13);
    }
}

// F at the centre reproduces any affine map x = A X + c exactly, on a distorted element.
TEST(Hex8, DeformationGradientOfAffineMap) {
  double x0[8], y0[8], z0[8], x[8], y[8], z[8];
  test::distorted_hex(13, 0.2, x0, y0, z0);
  const double a[3][3] = {{1.2, 0.1, -0.3}, {0.05, 0.8, 0.2}, {-0.1, 0.3, 1.1}};
  for (int n = 0; n < 8; ++n) {
    x[n] = a[0][0] * x0[n] + a[0][1] * y0[n] + a[0][2] * z0[n] + 0.5;
    y[n] = a[1][0] * x0[n] + a[1][1] * y0[n] + a[1][2] * z0[n] - 0.2;
    z[n] = a[2][0] * x0[n] + a[2][1] * y0[n] + a[2][2] * z0[n] + 1.0;
  }
  HexGeometry<double> g0, g;
  hex_geometry(x0, y0, z0, g0);
  hex_geometry(x, y, z, g);
  const Mat3<double> f = hex_deformation_gradient(g0, g);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(f.a[i][j], a[i][j], 1e-13) << i << j;
  // and the volume ratio is det F for an affine map
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = a[i][j];
  EXPECT_NEAR(g.volume / g0.volume, m.determinant(), 1e-13);
}

// Hourglass shape vectors gamma_alpha = Gamma_alpha - 1/V (e_alpha . B): orthogonal to the
// constant and linear fields, built from the kernel's mode transform.
TEST(Hex8, HourglassVectorsOrthogonalToRigidAndLinear) {
  double x[8], y[8], z[8], bx[8], by[8], bz[8];
  test::distorted_hex(11, 0.2, x, y, z);
  HexGeometry<double> g;
  hex_geometry(x, y, z, g);
  hex_gradient(g, bx, by, bz);
  for (int alpha = 4; alpha < 8; ++alpha) {
    // Gamma_alpha at the nodes: transposed transform of the unit mode vector
    double unit[8] = {0, 0, 0, 0, 0, 0, 0, 0}, gam[8];
    unit[alpha] = 1.0;
    hex_unmodes(unit, gam);
    double gamma[8];
    for (int a = 0; a < 8; ++a)
      gamma[a] =
          gam[a] - (g.e[alpha].x * bx[a] + g.e[alpha].y * by[a] + g.e[alpha].z * bz[a]) / g.volume;
    double s1 = 0, sx = 0, sy = 0, sz = 0;
    for (int a = 0; a < 8; ++a) {
      s1 += gamma[a];
      sx += gamma[a] * x[a];
      sy += gamma[a] * y[a];
      sz += gamma[a] * z[a];
    }
    EXPECT_NEAR(s1, 0.0, 1e-13);
    EXPECT_NEAR(sx, 0.0, 1e-13);
    EXPECT_NEAR(sy, 0.0, 1e-13);
    EXPECT_NEAR(sz, 0.0, 1e-13);
  }
  // the modes are orthogonal with |Gamma_k|^2 = 8
  for (int k = 0; k < 8; ++k)
    for (int l = 0; l < 8; ++l) {
      double uk[8] = {0}, ul[8] = {0}, gk[8], gl[8];
      uk[k] = 1;
      ul[l] = 1;
      hex_unmodes(uk, gk);
      hex_unmodes(ul, gl);
      double d = 0;
      for (int a = 0; a < 8; ++a) d += gk[a] * gl[a];
      EXPECT_EQ(d, k == l ? 8.0 : 0.0);
    }
}

HexOutput<double> run_element(const double* x, const double* y, const double* z, const double* vx,
                              const double* vy, const double* vz, HexControl ctl,
                              HexState<double>& st) {
  const ElasticParams mat = ElasticParams::from_young(7850, 210e9, 0.3);
  HexOutput<double> out;
  HexGeometry<double> g;
  hex_geometry(x, y, z, g);
  MaterialState<ElasticParams, double> ms;
  hex8_update(x, y, z, vx, vy, vz, 7850.0 * g.volume, mat, ctl, st, ms, out);
  return out;
}

// A linear velocity field gives no hourglass velocity, force or energy, in both forms.
TEST(Hex8, NoHourglassForceForLinearVelocity) {
  double x[8], y[8], z[8], vx[8], vy[8], vz[8];
  test::distorted_hex(5, 0.2, x, y, z);
  const double l[3][3] = {{0.3, -0.2, 0.5}, {0.1, 0.4, -0.3}, {0.25, 0.05, -0.1}};
  for (int a = 0; a < 8; ++a) {
    vx[a] = 1.0 + l[0][0] * x[a] + l[0][1] * y[a] + l[0][2] * z[a];
    vy[a] = -2.0 + l[1][0] * x[a] + l[1][1] * y[a] + l[1][2] * z[a];
    vz[a] = 0.5 + l[2][0] * x[a] + l[2][1] * y[a] + l[2][2] * z[a];
  }
  HexGeometry<double> g;
  hex_geometry(x, y, z, g);
  Vec3<double> ev[8];
  {
    double ex[8], ey[8], ez[8];
    hex_modes(vx, ex);
    hex_modes(vy, ey);
    hex_modes(vz, ez);
    for (int k = 0; k < 8; ++k) ev[k] = {ex[k], ey[k], ez[k]};
  }
  Mat3<double> lv = hex_velocity_gradient_v(g, ev);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      lv.a[i][j] /= g.volume;
      EXPECT_NEAR(lv.a[i][j], l[i][j], 1e-13);  // L is recovered exactly
    }
  Vec3<double> q[4];
  hourglass_velocities(g, ev, lv, q);
  for (auto& v : q) {
    EXPECT_NEAR(v.x, 0.0, 1e-13);
    EXPECT_NEAR(v.y, 0.0, 1e-13);
    EXPECT_NEAR(v.z, 0.0, 1e-13);
  }
  for (int form = 0; form < 2; ++form) {
    HexControl ctl;
    ctl.dt = 1e-6;
    ctl.hourglass = form == 0 ? HourglassParams{0.15, 0.0} : HourglassParams{0.0, 0.15};
    HexState<double> st{};
    run_element(x, y, z, vx, vy, vz, ctl, st);
    EXPECT_NEAR(st.e_hg, 0.0, 1e-20);
    for (auto& h : st.hgs) EXPECT_NEAR(std::abs(h.x) + std::abs(h.y) + std::abs(h.z), 0.0, 1e-6);
  }
}

// An hourglass velocity mode is resisted: the force opposes it and energy is absorbed.
TEST(Hex8, HourglassModeIsResisted) {
  double x[8], y[8], z[8], vx[8], vy[8], vz[8];
  for (int a = 0; a < 8; ++a) {
    x[a] = 0.5 * (1 + kXi[a]);
    y[a] = 0.5 * (1 + kEta[a]);
    z[a] = 0.5 * (1 + kZeta[a]);
    vx[a] = kXi[a] * kEta[a];  // the xi*eta mode in x
    vy[a] = 0.0;
    vz[a] = 0.0;
  }
  HexControl ctl;
  ctl.dt = 1e-7;
  ctl.hourglass = {0.1, 0.0};
  HexState<double> st{};
  const HexOutput<double> out = run_element(x, y, z, vx, vy, vz, ctl, st);
  double power = 0.0;
  for (int a = 0; a < 8; ++a) power += out.fx[a] * vx[a];
  EXPECT_LT(power, 0.0);
  EXPECT_GT(st.e_hg, 0.0);
  EXPECT_NEAR(st.e_int, 0.0, 1e-30);  // the mode has no uniform strain
}

// Internal force power equals the stress power: sum f_a . v_a = -V sigma : D (no hourglass).
TEST(Hex8, ForcePowerMatchesStressPower) {
  double x[8], y[8], z[8], vx[8], vy[8], vz[8];
  test::distorted_hex(9, 0.15, x, y, z);
  for (int a = 0; a < 8; ++a) {
    vx[a] = 0.1 * y[a] + 0.02 * z[a];
    vy[a] = -0.05 * x[a];
    vz[a] = 0.03 * z[a];
  }
  HexControl ctl;
  ctl.dt = 1e-6;
  ctl.hourglass = {0.0, 0.0};
  ctl.bulk = {0.0, 0.0};
  HexState<double> st{};
  st.sig = {1e6, -2e6, 5e5, 3e5, -1e5, 2e5};
  const HexOutput<double> out = run_element(x, y, z, vx, vy, vz, ctl, st);
  HexGeometry<double> g;
  hex_geometry(x, y, z, g);
  double power = 0.0;
  for (int a = 0; a < 8; ++a) power += out.fx[a] * vx[a] + out.fy[a] * vy[a] + out.fz[a] * vz[a];
  const Sym6<double> d{0.0, 0.0, 0.03, 0.025, 0.0, 0.01};  // sym of the field above
  EXPECT_NEAR(power, -g.volume * ddot(st.sig, d),
              1e-9 * std::abs(g.volume * ddot(st.sig, d)) + 1e-9);
}

// Objectivity: under a pure spin the Hughes-Winget update is exactly orthogonal, so stress
// invariants are preserved to round-off, and the stress follows the rotation R sigma R^T with a
// second-order angle error.
TEST(Hex8, JaumannUpdateObjectiveUnderRigidRotation) {
  const Sym6<double> sig0{3e6, -1e6, 2e6, 5e5, -4e5, 1e5};
  const Vec3<double> w{0.0, 0.0, 100.0};  // rad/s about z
  const double dt = 1e-5;
  const int steps = 1000;  // total angle 1 rad
  Sym6<double> s = sig0;
  for (int i = 0; i < steps; ++i) s = jaumann_rotate(s, w, dt);
  EXPECT_NEAR(trace(s), trace(sig0), 1e-9 * 3e6);
  EXPECT_NEAR(ddot(s, s), ddot(sig0, sig0), 1e-12 * ddot(sig0, sig0));
  const double th = 100.0 * dt * steps;
  Eigen::Matrix3d r;
  r << std::cos(th), -std::sin(th), 0, std::sin(th), std::cos(th), 0, 0, 0, 1;
  Eigen::Matrix3d m0;
  m0 << sig0.xx, sig0.xy, sig0.zx, sig0.xy, sig0.yy, sig0.yz, sig0.zx, sig0.yz, sig0.zz;
  const Eigen::Matrix3d ref = r * m0 * r.transpose();
  // Cayley rotation angle per step: 2 atan(w dt / 2), error ~ (w dt)^3 / 12 per step
  EXPECT_NEAR(s.xx, ref(0, 0), 1e-4 * 3e6);
  EXPECT_NEAR(s.xy, ref(0, 1), 1e-4 * 3e6);
  EXPECT_NEAR(s.yz, ref(1, 2), 1e-4 * 3e6);
  EXPECT_NEAR(s.zz, ref(2, 2), 1e-9 * 3e6);
  // and through the element: a rigidly spinning, pre-stressed element keeps its invariants
  double x[8], y[8], z[8], vx[8], vy[8], vz[8];
  test::distorted_hex(2, 0.1, x, y, z);
  for (int a = 0; a < 8; ++a) {
    vx[a] = -w.z * y[a];
    vy[a] = w.z * x[a];
    vz[a] = 0.0;
  }
  HexControl ctl;
  ctl.dt = dt;
  HexState<double> st{};
  st.sig = sig0;
  run_element(x, y, z, vx, vy, vz, ctl, st);
  EXPECT_NEAR(ddot(st.sig, st.sig), ddot(sig0, sig0), 1e-12 * ddot(sig0, sig0));
  EXPECT_NEAR(trace(st.sig), trace(sig0), 1e-6);
}

}  // namespace
}  // namespace blunt
