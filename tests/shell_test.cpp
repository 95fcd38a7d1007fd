// The Belytschko-Lin-Tsay shell (kernels/shell4.hpp) and its integration in the solver (issue 9):
// kernel identities (rigid motion, force-energy conjugacy, the time step against the assembled
// mesh's highest frequency), membrane and bending patch tests on distorted meshes, a cantilever
// against beam theory, the membrane wave speed, scalar == SIMD, serial == 2 threads, a shell
// skin on a brick core, Johnson-Cook plane-stress flow and erosion, bad input, scene files and
// field output.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>

#include "engine/error.hpp"
#include "engine/history.hpp"
#include "engine/passes.hpp"
#include "engine/shells.hpp"
#include "engine/simd.hpp"
#include "engine/solver.hpp"
#include "io/field_output.hpp"
#include "io/h5.hpp"
#include "io/scene_reader.hpp"
#include "scenes/block.hpp"
#include "scenes/scene_spec.hpp"
#include "scenes/shapes.hpp"
#include "simd_util.hpp"
#include "test_util.hpp"

namespace blunt {
namespace {

using simd::Batch;
using test::same_bits;
constexpr std::size_t W = simd::kLanes;

ElasticParams steel(double nu = 0.3) { return ElasticParams::from_young(7800.0, 200e9, nu); }

JohnsonCookParams jc_steel(double eps_fail = 1e30) {
  JohnsonCookParams p;
  p.density = 7800;
  p.shear = 200e9 / 2.6;
  p.bulk = 200e9 / 1.2;
  p.a = 200e6;
  p.b = 300e6;
  p.n = 0.3;
  p.eps_fail = eps_fail;
  return p;
}

ShellControl shell_control(double t, HourglassParams hg = {0.0, 0.05}, int nip = 5) {
  ShellControl c;
  c.thickness = t;
  c.nip = nip;
  c.hourglass = hg;
  return c;
}

// A plate of nu x nv shells in the plane origin + X a + Y b (a, b orthonormal), X in [0, lx],
// Y in [0, ly], the interior nodes moved in-plane by up to `distort` of a cell, node (i, j) at
// i + (nu + 1) j. Returns the builder's node indices.
std::vector<std::int32_t> distorted_plate(ModelBuilder& b, int part, int nu, int nv, double lx,
                                          double ly, double distort, unsigned seed,
                                          const std::array<double, 3>& o = {0, 0, 0},
                                          const std::array<double, 3>& a = {1, 0, 0},
                                          const std::array<double, 3>& bb = {0, 1, 0}) {
  const std::array<double, 3> e1{lx * a[0], lx * a[1], lx * a[2]};
  const std::array<double, 3> e2{ly * bb[0], ly * bb[1], ly * bb[2]};
  std::vector<std::int32_t> ids = add_plate(b, part, o, e1, e2, nu, nv);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-distort, distort);
  for (int j = 1; j < nv; ++j)
    for (int i = 1; i < nu; ++i) {
      const double dx = u(rng) * lx / nu, dy = u(rng) * ly / nv;
      b.move_node(ids[static_cast<std::size_t>(i + (nu + 1) * j)], dx * a[0] + dy * bb[0],
                  dx * a[1] + dy * bb[1], dx * a[2] + dy * bb[2]);
    }
  return ids;
}

std::array<double, 3> normalized(std::array<double, 3> v) {
  const double l = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  return {v[0] / l, v[1] / l, v[2] / l};
}
std::array<double, 3> cross3(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// All shell chunks (dt), then the nodal assembly of forces and moments (no integration of the
// translations; the rotational pass also sums the moments into rot.m*).
void shell_forces(Model& m, double dt, bool use_simd = true) {
  for (const ShellChunk& c : m.shell_chunks) {
    ShellChunkResult r;
    shell_force_chunk(m, c, dt, r, use_simd);
    ASSERT_LT(r.bad, 0);
  }
  for (std::size_t c = 0; c < m.num_node_chunks; ++c) node_assemble_chunk(m, c);
  for (std::size_t c = 0; c < m.num_rot_chunks; ++c) {
    RotChunkResult r;
    rot_integrate_chunk(m, c, 0.0, 0.0, r);
  }
}

double min_shell_dt(Model& m) {
  double dt = 1e300;
  for (const ShellChunk& c : m.shell_chunks) {
    ShellChunkResult r;
    shell_force_chunk(m, c, 0.0, r);
    dt = std::min(dt, r.dt_min);
  }
  return dt;
}

// A control ready for a direct kernel call: moduli, state layout and dt filled in.
template <class Mat>
ShellControl kernel_control(const Mat& mat, ShellControl c, double dt = 1e-7) {
  c.mod = shell_moduli(mat);
  c.layout = shell_layout(mat, c.nip, c.hourglass.kappa_stiff != 0.0);
  c.dt = dt;
  if (c.fail_points == 0) c.fail_points = c.nip / 2 + 1;
  return c;
}

// Positions at t_n of a solver's model (the stores hold x_{n+1} after step()).
struct Positions {
  std::vector<double> x, y, z;
};
Positions positions_at_tn(const Solver& s) {
  const std::size_t n = s.model().num_nodes();
  Positions p{std::vector<double>(n), std::vector<double>(n), std::vector<double>(n)};
  for (std::size_t i = 0; i < n; ++i) {
    double pos[3], vel[3];
    s.node_state(i, pos, vel);
    p.x[i] = pos[0];
    p.y[i] = pos[1];
    p.z[i] = pos[2];
  }
  return p;
}

// ---- kernel identities ------------------------------------------------------------------------

// A flat, distorted quadrilateral in a tilted plane; its area (m^2) if asked.
void tilted_quad(unsigned seed, double x[4], double y[4], double z[4], double* area = nullptr) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.15, 0.15);
  const std::array<double, 3> a = normalized({1.0, 0.4, -0.3});
  const std::array<double, 3> b = normalized(cross3(normalized({0.2, 0.1, 1.0}), a));
  const double px[4] = {0.0, 1.0, 1.1, -0.1}, py[4] = {0.0, 0.1, 0.9, 1.0};
  double ps[4], pt[4];
  for (int i = 0; i < 4; ++i) {
    const double s = 0.01 * (px[i] + u(rng)), t = 0.01 * (py[i] + u(rng));
    ps[i] = s;
    pt[i] = t;
    x[i] = 0.1 + s * a[0] + t * b[0];
    y[i] = -0.2 + s * a[1] + t * b[1];
    z[i] = 0.3 + s * a[2] + t * b[2];
  }
  if (area)  // the shoelace formula in the plane's coordinates
    *area = 0.5 * ((ps[0] * pt[1] - ps[1] * pt[0]) + (ps[1] * pt[2] - ps[2] * pt[1]) +
                   (ps[2] * pt[3] - ps[3] * pt[2]) + (ps[3] * pt[0] - ps[0] * pt[3]));
}

TEST(ShellKernel, RigidMotionGivesNoStrainAndNoForce) {
  const ElasticParams mat = steel();
  const ShellControl ctl = kernel_control(mat, shell_control(1e-3, {0.1, 0.0}));
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (unsigned seed = 1; seed <= 10; ++seed) {
    ShellNodes<double> nd;
    double area = 0.0;
    tilted_quad(seed, nd.x, nd.y, nd.z, &area);
    const double v0[3] = {u(rng), u(rng), u(rng)},
                 om[3] = {300 * u(rng), 300 * u(rng), 300 * u(rng)};
    for (int i = 0; i < 4; ++i) {
      const double r[3] = {nd.x[i] - 0.1, nd.y[i] + 0.2, nd.z[i] - 0.3};
      nd.vx[i] = v0[0] + om[1] * r[2] - om[2] * r[1];
      nd.vy[i] = v0[1] + om[2] * r[0] - om[0] * r[2];
      nd.vz[i] = v0[2] + om[0] * r[1] - om[1] * r[0];
      nd.wx[i] = om[0];
      nd.wy[i] = om[1];
      nd.wz[i] = om[2];
    }
    double s[kShellMaxState] = {};
    double ei = 0.0, eh = 0.0;
    ShellOutput<double> out;
    shell4_update(nd, mat, ctl, s, ei, eh, out);
    // a unit strain rate would give sigma ~ E dt = 2e4 Pa and forces ~ 2e4 t L = 0.2 N
    for (int i = 0; i < ctl.layout.count; ++i) EXPECT_LE(std::abs(s[i]), 1e-6) << "seed " << seed;
    for (int i = 0; i < 4; ++i) {
      EXPECT_LE(std::abs(out.fx[i]) + std::abs(out.fy[i]) + std::abs(out.fz[i]), 1e-9);
      EXPECT_LE(std::abs(out.mx[i]) + std::abs(out.my[i]) + std::abs(out.mz[i]), 1e-11);
    }
    EXPECT_NEAR(out.area, area, 1e-14);
  }
}

// The nodal forces and moments are conjugate to the energy: from a zero state, one update adds
// 1/2 dt of the force power to e_int + e_hg (stiffness hourglass: also 1/2 dt of its power).
TEST(ShellKernel, ForcePowerMatchesEnergy) {
  const ElasticParams mat = steel();
  const ShellControl ctl = kernel_control(mat, shell_control(2e-3, {0.0, 0.1}));
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (unsigned seed = 1; seed <= 10; ++seed) {
    ShellNodes<double> nd;
    tilted_quad(seed, nd.x, nd.y, nd.z);
    for (int i = 0; i < 4; ++i) {
      nd.vx[i] = u(rng);
      nd.vy[i] = u(rng);
      nd.vz[i] = u(rng);
      nd.wx[i] = 100 * u(rng);
      nd.wy[i] = 100 * u(rng);
      nd.wz[i] = 100 * u(rng);
    }
    double s[kShellMaxState] = {};
    double ei = 0.0, eh = 0.0;
    ShellOutput<double> out;
    shell4_update(nd, mat, ctl, s, ei, eh, out);
    double p = 0.0;
    for (int i = 0; i < 4; ++i)
      p -= out.fx[i] * nd.vx[i] + out.fy[i] * nd.vy[i] + out.fz[i] * nd.vz[i] +
           out.mx[i] * nd.wx[i] + out.my[i] * nd.wy[i] + out.mz[i] * nd.wz[i];
    EXPECT_GT(ei, 0.0);
    EXPECT_GT(eh, 0.0);
    EXPECT_NEAR(ei + eh, 0.5 * ctl.dt * p, 1e-12 * std::abs(ei + eh)) << "seed " << seed;
  }
}

// The element time step (without the safety factor) is below the critical step 2 / omega_max of
// the assembled, free, lumped-mass mesh with the scaled rotary inertia (stiffness from finite
// differences of the pass: unit velocities, dt = 1, zero state), and not far below it.
TEST(ShellKernel, TimeStepBelowTheAssembledMeshLimit) {
  struct Case {
    double t, nu, distort;
    int nu_el, nv_el;
  };
  for (const Case& cs :
       {Case{0.5e-3, 0.3, 0.15, 3, 2}, Case{8e-3, 0.3, 0.15, 3, 2}, Case{2e-3, 0.45, 0.2, 3, 2},
        Case{0.2e-3, 0.0, 0.0, 1, 1}, Case{20e-3, 0.3, 0.0, 2, 2}}) {
    SCOPED_TRACE("t " + std::to_string(cs.t) + " nu " + std::to_string(cs.nu));
    ModelBuilder b;
    const int p = b.add_shell_part("plate", "steel", steel(cs.nu), shell_control(cs.t));
    distorted_plate(b, p, cs.nu_el, cs.nv_el, 0.01 * cs.nu_el, 0.01 * cs.nv_el, cs.distort, 7);
    const Model m0 = b.build();
    const std::size_t nn = m0.num_nodes(), n = 6 * nn;
    Eigen::MatrixXd k(n, n);
    Eigen::VectorXd mass(n);
    for (std::size_t i = 0; i < nn; ++i) {
      const int d = m0.rot.find(static_cast<std::int32_t>(i));
      ASSERT_GE(d, 0);
      for (int a = 0; a < 3; ++a) {
        mass(static_cast<Eigen::Index>(6 * i + a)) = m0.nodes.mass[i];
        mass(static_cast<Eigen::Index>(6 * i + 3 + a)) =
            m0.rot.inertia[static_cast<std::size_t>(d)];
      }
    }
    for (std::size_t j = 0; j < n; ++j) {
      Model m = m0;
      const std::size_t i = j / 6, a = j % 6;
      const auto d = static_cast<std::size_t>(m.rot.find(static_cast<std::int32_t>(i)));
      AlignedVector<double>* v[6] = {&m.nodes.vx, &m.nodes.vy, &m.nodes.vz,
                                     &m.rot.wx,   &m.rot.wy,   &m.rot.wz};
      (*v[a])[a < 3 ? i : d] = 1.0;
      shell_forces(m, 1.0);
      for (std::size_t r = 0; r < nn; ++r) {
        const auto dr = static_cast<std::size_t>(m.rot.find(static_cast<std::int32_t>(r)));
        const double f[6] = {m.nodes.fx[r], m.nodes.fy[r], m.nodes.fz[r],
                             m.rot.mx[dr],  m.rot.my[dr],  m.rot.mz[dr]};
        for (int c = 0; c < 6; ++c)
          k(static_cast<Eigen::Index>(6 * r + c), static_cast<Eigen::Index>(j)) = -f[c];
      }
    }
    EXPECT_LE((k - k.transpose()).cwiseAbs().maxCoeff(), 1e-9 * k.cwiseAbs().maxCoeff());
    const Eigen::VectorXd is = mass.cwiseSqrt().cwiseInverse();
    const Eigen::MatrixXd a = is.asDiagonal() * (0.5 * (k + k.transpose())) * is.asDiagonal();
    const double lmax = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(a).eigenvalues().maxCoeff();
    const double dt_crit = 2.0 / std::sqrt(lmax);
    Model m = m0;
    const double dt_est = min_shell_dt(m);
    // (a square of nu = 0 is exactly critical in its uniaxial mode: round-off allowed)
    EXPECT_LE(dt_est, dt_crit * (1.0 + 1e-9));
    EXPECT_GE(dt_est, 0.6 * dt_crit);
    std::printf("shell dt: t %g nu %g: estimate / critical %.4f\n", cs.t, cs.nu, dt_est / dt_crit);
  }
}

// ---- patch tests --------------------------------------------------------------------------------

// Membrane: an affine in-plane motion of a distorted patch in a tilted plane (interior nodes free)
// keeps the stress uniform, over many cycles of finite rotation and strain.
TEST(ShellPatch, MembraneUniformStressOnDistortedMesh) {
  const std::array<double, 3> a = normalized({1.0, 0.3, 0.2});
  const std::array<double, 3> bb = normalized(cross3(normalized({-0.2, 0.1, 1.0}), a));
  const std::array<double, 3> o = {0.01, 0.02, -0.03};
  ModelBuilder b;
  const int p = b.add_shell_part("patch", "steel", steel(0.3), shell_control(2e-3));
  const int nx = 4, ny = 3;
  const std::vector<std::int32_t> ids =
      distorted_plate(b, p, nx, ny, 0.24, 0.12, 0.25, 11, o, a, bb);
  Model m = b.build();
  // v = G (X, Y) in the plane basis, G with stretch, shear and spin (1/s)
  const double g[2][2] = {{20.0, 35.0}, {-15.0, -8.0}};
  VelocityBC bc = test::velocity_bc("edge", kDofAll, {});
  for (std::size_t i = 0; i < m.num_nodes(); ++i) {
    const double r[3] = {m.nodes.x[i] - o[0], m.nodes.y[i] - o[1], m.nodes.z[i] - o[2]};
    const double X = r[0] * a[0] + r[1] * a[1] + r[2] * a[2];
    const double Y = r[0] * bb[0] + r[1] * bb[1] + r[2] * bb[2];
    const double vu = g[0][0] * X + g[0][1] * Y, vv = g[1][0] * X + g[1][1] * Y;
    const double v[3] = {vu * a[0] + vv * bb[0], vu * a[1] + vv * bb[1], vu * a[2] + vv * bb[2]};
    m.nodes.vx[i] = v[0];
    m.nodes.vy[i] = v[1];
    m.nodes.vz[i] = v[2];
    const bool edge = X < 1e-9 || Y < 1e-9 || X > 0.24 - 1e-9 || Y > 0.12 - 1e-9;
    if (!edge) continue;
    bc.nodes.push_back(static_cast<std::int32_t>(i));
    bc.vx.push_back(v[0]);
    bc.vy.push_back(v[1]);
    bc.vz.push_back(v[2]);
  }
  ASSERT_EQ(bc.nodes.size(), ids.size() - 6);
  m.velocity_bcs.push_back(bc);
  apply_velocity_bcs(m);
  Executor exec(1);
  SolverOptions opt;
  opt.t_end = 1.0;
  Solver s(m, exec, opt);
  for (int c = 0; c < 400; ++c) s.step();
  EXPECT_GT(s.time(), 1e-3);  // strains and rotations of a few per cent
  const Positions x = positions_at_tn(s);
  const ShellGroup& sg = s.model().shells[0];
  std::vector<Sym6<double>> sig;
  for (std::size_t e = 0; e < sg.num_elem; ++e)
    sig.push_back(
        shell_stress_global(sg, e, 2, shell_frame_at(sg, e, x.x.data(), x.y.data(), x.z.data())));
  const double* s0 = &sig[0].xx;
  double scale = 0.0;
  for (int c = 0; c < 6; ++c) scale = std::max(scale, std::abs(s0[c]));
  EXPECT_GT(scale, 1e7);
  for (std::size_t e = 1; e < sig.size(); ++e) {
    const double* se = &sig[e].xx;
    for (int c = 0; c < 6; ++c)
      EXPECT_NEAR(se[c], s0[c], 1e-10 * scale) << "element " << e << " component " << c;
  }
  // the same stress at every point through the thickness (no bending), no transverse shear
  for (std::size_t e = 0; e < sg.num_elem; ++e) {
    EXPECT_NEAR(sg.at(2 + 0, e), sg.at(2 + 3 * 4 + 0, e), 1e-10 * scale);
    EXPECT_LE(std::abs(sg.at(0, e)) + std::abs(sg.at(1, e)), 1e-10 * scale);
  }
}

// Bending: a Kirchhoff field of constant curvature rate (w quadratic, rotations linear and
// compatible) on a distorted flat mesh gives the exact uniform moments, no transverse shear, no
// hourglass force and no residual at the interior nodes.
TEST(ShellPatch, ConstantCurvatureOnDistortedMesh) {
  const double t = 4e-3, nu = 0.3;
  ModelBuilder b;
  const int p = b.add_shell_part("patch", "steel", steel(nu), shell_control(t, {0.0, 0.05}));
  const int nx = 4, ny = 3;
  distorted_plate(b, p, nx, ny, 0.2, 0.15, 0.3, 5);
  Model m = b.build();
  const double ka = 3.0, kb = -1.2, kc = 2.0;  // curvature rates k_xx, k_xy, k_yy, 1/(m s)
  for (std::size_t i = 0; i < m.num_nodes(); ++i) {
    const double x = m.nodes.x[i], y = m.nodes.y[i];
    m.nodes.vz[i] = -0.5 * (ka * x * x + 2.0 * kb * x * y + kc * y * y);
    const auto d = static_cast<std::size_t>(m.rot.find(static_cast<std::int32_t>(i)));
    m.rot.wx[d] = -(kb * x + kc * y);
    m.rot.wy[d] = ka * x + kb * y;
  }
  const double dt = 1e-7;
  shell_forces(m, dt);
  const ShellModuli& md = m.shells[0].control.mod;
  const double dd = md.young * t * t * t / (12.0 * (1.0 - nu * nu)) * dt;
  const double exact[3] = {dd * (ka + nu * kc), dd * (kc + nu * ka), dd * (1.0 - nu) * kb};
  const ShellGroup& g = m.shells[0];
  for (std::size_t e = 0; e < g.num_elem; ++e) {
    double ml[3] = {0, 0, 0};
    for (int k = 0; k < g.control.nip; ++k) {
      double zeta, w;
      shell_gauss_point(g.control.nip, k, zeta, w);
      for (int c = 0; c < 3; ++c) ml[c] += 0.5 * t * w * 0.5 * t * zeta * g.at(2 + 3 * k + c, e);
    }
    const ShellFrame<double> f =
        shell_frame_at(g, e, m.nodes.x.data(), m.nodes.y.data(), m.nodes.z.data());
    ASSERT_NEAR(f.e3.z, 1.0, 1e-12);
    const double c = f.e1.x, s = f.e1.y;  // local -> global (2D rotation)
    const double mxx = c * c * ml[0] - 2 * c * s * ml[2] + s * s * ml[1];
    const double myy = s * s * ml[0] + 2 * c * s * ml[2] + c * c * ml[1];
    const double mxy = c * s * (ml[0] - ml[1]) + (c * c - s * s) * ml[2];
    EXPECT_NEAR(mxx, exact[0], 1e-10 * std::abs(exact[0])) << "element " << e;
    EXPECT_NEAR(myy, exact[1], 1e-10 * std::abs(exact[1])) << "element " << e;
    EXPECT_NEAR(mxy, exact[2], 1e-10 * std::abs(exact[2])) << "element " << e;
    EXPECT_LE(std::abs(g.at(0, e)) + std::abs(g.at(1, e)), 1e-10 * std::abs(exact[0]) / (t * t));
    // against what an uncorrected w mode would store, ~ k_w dt |w| (kernels/shell4.hpp)
    const double qs_scale = 0.05 * md.shear * t * t * t / (0.05 * 0.05) * dt * 0.06;
    for (int a = 0; a < 5; ++a)
      EXPECT_LE(std::abs(g.at(g.control.layout.hg + a, e)), 1e-10 * qs_scale);
  }
  // residuals: interior nodes against the boundary's
  double fb = 0.0, mb = 0.0, fi = 0.0, mi = 0.0;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const auto n = static_cast<std::size_t>(i + (nx + 1) * j);
      const auto d = static_cast<std::size_t>(m.rot.find(static_cast<std::int32_t>(n)));
      const double f = std::abs(m.nodes.fx[n]) + std::abs(m.nodes.fy[n]) + std::abs(m.nodes.fz[n]);
      const double mo = std::abs(m.rot.mx[d]) + std::abs(m.rot.my[d]) + std::abs(m.rot.mz[d]);
      const bool interior = i > 0 && i < nx && j > 0 && j < ny;
      (interior ? fi : fb) = std::max(interior ? fi : fb, f);
      (interior ? mi : mb) = std::max(interior ? mi : mb, mo);
    }
  EXPECT_GT(mb, 0.0);
  EXPECT_LE(mi, 1e-10 * mb);
  EXPECT_LE(fi, 1e-10 * mb / 0.05);  // a moment per 5 cm
}

// ---- verification -------------------------------------------------------------------------------

// A cantilever plate (nu = 0), clamped at x = 0, its tip pushed by delta and held, damped to
// rest (dynamic relaxation): the tip reaction is P = delta / (L^3 / (3 E I) + L / (kappa G b t))
// (Euler-Bernoulli plus Timoshenko shear) within 3 %.
TEST(ShellVerification, CantileverTipLoadMatchesBeamTheory) {
  const double len = 0.1, width = 0.02, t = 5e-3, e_mod = 200e9;
  ModelBuilder b;
  const int p = b.add_shell_part("beam", "steel", ElasticParams::from_young(7800, e_mod, 0.0),
                                 shell_control(t));
  const int nx = 20, ny = 4;
  const std::vector<std::int32_t> ids =
      add_plate(b, p, {0, 0, 0}, {len, 0, 0}, {0, width, 0}, nx, ny);
  Model m = b.build();
  const double v_tip = 0.1, t_push = 1e-3;  // delta = 0.1 mm
  std::vector<std::int32_t> root, tip;
  for (int j = 0; j <= ny; ++j) {
    root.push_back(ids[static_cast<std::size_t>((nx + 1) * j)]);
    tip.push_back(ids[static_cast<std::size_t>(nx + (nx + 1) * j)]);
  }
  m.velocity_bcs = {test::velocity_bc("root", kDofAll, root, {0, 0, 0}, kDofAll),
                    test::velocity_bc("tip", kDofZ, tip, {0, 0, v_tip})};
  apply_velocity_bcs(m);
  Executor exec(1);
  SolverOptions opt;
  opt.t_end = 1.0;
  Solver s(m, exec, opt);
  Model& mm = s.model();
  const double omega1 = 1.875 * 1.875 * std::sqrt(e_mod * t * t / (12.0 * 7800.0)) / (len * len);
  bool held = false;
  double p_tip = 0.0;
  for (int c = 0; c < 20000; ++c) {
    s.step();
    if (!held && s.time() >= t_push) {  // hold the tip: its targets to zero
      for (std::int32_t i : mm.velocity_bcs[1].nodes)
        mm.nodes.vpz[static_cast<std::size_t>(i)] = 0.0;
      held = true;
    }
    if (held) {  // damping of the first mode (a fraction of critical), translations and rotations
      const double f = 1.0 - 2.0 * 0.8 * omega1 * s.dt();
      for (auto* v : {&mm.nodes.vx, &mm.nodes.vy, &mm.nodes.vz, &mm.rot.wx, &mm.rot.wy, &mm.rot.wz})
        for (double& x : *v) x *= f;
    }
    p_tip = 0.0;
    for (std::int32_t i : mm.velocity_bcs[1].nodes)
      p_tip += mm.nodes.rz[static_cast<std::size_t>(i)];
  }
  double delta = 0.0;
  for (std::int32_t i : mm.velocity_bcs[1].nodes) {
    double pos[3], vel[3];
    s.node_state(static_cast<std::size_t>(i), pos, vel);
    delta += pos[2] / (ny + 1);
  }
  EXPECT_NEAR(delta, v_tip * t_push, 0.01 * v_tip * t_push);
  const double inertia = width * t * t * t / 12.0, g_mod = 0.5 * e_mod;
  const double compliance =
      len * len * len / (3.0 * e_mod * inertia) + len / (5.0 / 6.0 * g_mod * width * t);
  const double p_beam = delta / compliance;
  EXPECT_NEAR(p_tip, p_beam, 0.03 * p_beam)
      << "P " << p_tip << " N, beam theory " << p_beam << " N";
  EXPECT_NEAR(p_tip, p_beam, 0.01 * p_beam);  // in fact well within 1 %
}

// A plane-strain plate strip (lateral and out-of-plane motion held) struck at one end: the front
// travels at c = sqrt(E / (rho (1 - nu^2))) and carries sigma = rho c v.
TEST(ShellVerification, MembraneWaveSpeed) {
  const double len = 0.2, h = 1e-3, rho = 7800.0, e_mod = 200e9, nu = 0.3, v0 = 1.0;
  ModelBuilder b;
  const int p = b.add_shell_part("strip", "steel", ElasticParams::from_young(rho, e_mod, nu),
                                 shell_control(1e-3, {0.0, 0.0}));
  const int nx = 200;
  const std::vector<std::int32_t> ids = add_plate(b, p, {0, 0, 0}, {len, 0, 0}, {0, h, 0}, nx, 1);
  Model m = b.build();
  const auto all = test::nodes_where(m, [](double, double, double) { return true; });
  m.velocity_bcs = {test::velocity_bc("lateral", kDofY | kDofZ, all),
                    test::velocity_bc("end", kDofAll, {ids[0], ids[nx + 1]}, {v0, 0, 0})};
  apply_velocity_bcs(m);
  Executor exec(1);
  SolverOptions opt;
  const double c = std::sqrt(e_mod / (rho * (1.0 - nu * nu)));
  opt.t_end = 0.5 * len / c;  // the front at mid-length
  Solver s(m, exec, opt);
  while (!s.finished()) s.step();
  const ShellGroup& g = s.model().shells[0];
  // the front: where the (compressive) stress crosses half the plateau
  const double plateau = rho * c * v0;
  double x_front = -1.0;
  for (std::size_t e = 0; e + 1 < g.num_elem; ++e)
    if (-g.at(2 + 3 * 2, e) >= 0.5 * plateau && -g.at(2 + 3 * 2, e + 1) < 0.5 * plateau) {
      const double s0 = -g.at(2 + 3 * 2, e), s1 = -g.at(2 + 3 * 2, e + 1);
      x_front = (static_cast<double>(e) + 0.5 + (s0 - 0.5 * plateau) / (s0 - s1)) * len / nx;
      break;
    }
  EXPECT_NEAR(x_front / s.time(), c, 0.02 * c);
  double mean = 0.0;  // behind the front, away from the struck end
  for (std::size_t e = 20; e < 70; ++e) mean += -g.at(2 + 3 * 2, e) / 50.0;
  EXPECT_NEAR(mean, plateau, 0.01 * plateau);
}

// ---- scalar == SIMD ---------------------------------------------------------------------------

using test::from_lanes;
using test::lane;

template <class Mat>
void compare_scalar_batch(const Mat& mat, const ShellControl& ctl0, double rel, unsigned seed0) {
  const ShellControl ctl = kernel_control(mat, ctl0);
  for (unsigned seed = seed0; seed < seed0 + 5; ++seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    double node[9][4][W];
    double st[kShellMaxState][W];
    for (std::size_t l = 0; l < W; ++l) {
      double x[4], y[4], z[4];
      tilted_quad(seed * 31 + static_cast<unsigned>(l), x, y, z);
      for (int i = 0; i < 4; ++i) {
        node[0][i][l] = x[i];
        node[1][i][l] = y[i];
        node[2][i][l] = z[i] + 2e-4 * u(rng);  // a little warped
        for (int c = 3; c < 6; ++c) node[c][i][l] = 2.0 * u(rng);
        for (int c = 6; c < 9; ++c) node[c][i][l] = 200.0 * u(rng);
      }
      double init[kShellMaxState] = {};
      shell_initial_state(mat, ctl.layout, init);
      for (int i = 0; i < ctl.layout.count; ++i) st[i][l] = init[i];
      for (int i = 0; i < 2 + 3 * ctl.nip; ++i) st[i][l] = 4e8 * u(rng);  // beyond yield (JC)
      if (ctl.layout.eps >= 0)
        for (int k = 0; k < ctl.nip; ++k)
          st[ctl.layout.eps + k][l] = l % 2 ? 0.0 : 0.02 * (1 + u(rng));
      if (ctl.layout.hg >= 0)
        for (int a = 0; a < 5; ++a) st[ctl.layout.hg + a][l] = 10.0 * u(rng);
    }
    ShellNodes<Batch> nb;
    Batch* nbp[9] = {nb.x, nb.y, nb.z, nb.vx, nb.vy, nb.vz, nb.wx, nb.wy, nb.wz};
    for (int c = 0; c < 9; ++c)
      for (int i = 0; i < 4; ++i) nbp[c][i] = from_lanes(node[c][i]);
    Batch sb[kShellMaxState];
    for (int i = 0; i < ctl.layout.count; ++i) sb[i] = from_lanes(st[i]);
    Batch eib(1.0), ehb(0.5);
    ShellOutput<Batch> ob;
    shell4_update(nb, mat, ctl, sb, eib, ehb, ob);
    for (std::size_t l = 0; l < W; ++l) {
      ShellNodes<double> ns;
      double* nsp[9] = {ns.x, ns.y, ns.z, ns.vx, ns.vy, ns.vz, ns.wx, ns.wy, ns.wz};
      for (int c = 0; c < 9; ++c)
        for (int i = 0; i < 4; ++i) nsp[c][i] = node[c][i][l];
      double ss[kShellMaxState];
      for (int i = 0; i < ctl.layout.count; ++i) ss[i] = st[i][l];
      double ei = 1.0, eh = 0.5;
      ShellOutput<double> os;
      shell4_update(ns, mat, ctl, ss, ei, eh, os);
      auto near = [&](double a, double bv, const char* what) {
        if (rel == 0.0)
          EXPECT_LE(test::ulp_distance(a, bv), 2)
              << what << " lane " << l << ": " << a << " vs " << bv;
        else
          EXPECT_NEAR(a, bv, rel * (std::abs(a) + 1e-30)) << what << " lane " << l;
      };
      double fmax = 0.0, mmax = 0.0;
      for (int i = 0; i < 4; ++i) {
        fmax = std::max({fmax, std::abs(os.fx[i]), std::abs(os.fy[i]), std::abs(os.fz[i])});
        mmax = std::max({mmax, std::abs(os.mx[i]), std::abs(os.my[i]), std::abs(os.mz[i])});
      }
      for (int i = 0; i < 4; ++i) {
        const double fs[6] = {os.fx[i], os.fy[i], os.fz[i], os.mx[i], os.my[i], os.mz[i]};
        const Batch* fb[6] = {ob.fx, ob.fy, ob.fz, ob.mx, ob.my, ob.mz};
        for (int c = 0; c < 6; ++c) {
          if (rel == 0.0)
            near(fs[c], lane(fb[c][i], l), "force/moment");
          else
            EXPECT_NEAR(fs[c], lane(fb[c][i], l), rel * (c < 3 ? fmax : mmax)) << "lane " << l;
        }
      }
      for (int i = 0; i < ctl.layout.count; ++i) {
        if (rel == 0.0)
          near(ss[i], lane(sb[i], l), "state");
        else
          EXPECT_NEAR(ss[i], lane(sb[i], l), rel * 4e8 + 1e-12) << "state " << i << " lane " << l;
      }
      near(os.dt, lane(ob.dt, l), "dt");
      near(os.area, lane(ob.area, l), "area");
      near(ei, lane(eib, l), "e_int");
      near(eh, lane(ehb, l), "e_hg");
    }
  }
}

TEST(ShellSimd, KernelScalarEqualsBatch) {
  compare_scalar_batch(steel(), shell_control(1e-3, {0.0, 0.05}), 0.0, 1);
  compare_scalar_batch(steel(), shell_control(1e-3, {0.1, 0.0}, 3), 0.0, 11);
  JohnsonCookParams jc = jc_steel(0.03);
  jc.c = 0.022;
  compare_scalar_batch(jc, shell_control(1e-3, {0.0, 0.05}), 1e-10, 21);
  jc.thermal = true;
  jc.cv = 477;
  jc.t_melt = 1800;
  jc.m = 1.0;
  compare_scalar_batch(jc, shell_control(1e-3, {0.1, 0.0}, 4), 1e-10, 31);
}

Model moving_plate(int nu, int nv, const MaterialParams& mat, const ShellControl& ctl) {
  ModelBuilder b;
  const int p = b.add_shell_part("plate", "m", mat, ctl);
  distorted_plate(b, p, nu, nv, 0.01 * nu, 0.01 * nv, 0.2, 3, {0, 0, 0}, normalized({1, 0, 0.2}),
                  {0, 1, 0});
  Model m = b.build();
  for (std::size_t i = 0; i < m.num_nodes(); ++i) {
    const double x = m.nodes.x[i], y = m.nodes.y[i];
    m.nodes.vx[i] = 3.0 * y + 0.5 * std::sin(200 * x);
    m.nodes.vy[i] = -2.0 * x + 0.3 * std::cos(150 * y);
    m.nodes.vz[i] = 2.0 * std::sin(100 * x) * std::cos(80 * y);
  }
  for (std::size_t d = 0; d < m.rot.size(); ++d) {
    const auto i = static_cast<std::size_t>(m.rot.node[d]);
    m.rot.wx[d] = 50.0 * std::cos(90 * m.nodes.y[i]);
    m.rot.wy[d] = -70.0 * std::sin(60 * m.nodes.x[i]);
    m.rot.wz[d] = 5.0;
  }
  return m;
}

// The pass: the SIMD path with gathers and aligned stores equals the scalar path on a model.
TEST(ShellSimd, PassOnModel) {
  for (int form = 0; form < 2; ++form) {
    const ShellControl ctl =
        shell_control(1e-3, form ? HourglassParams{0.1, 0.0} : HourglassParams{0.0, 0.05});
    Model a = moving_plate(13, 11, steel(), ctl), b = moving_plate(13, 11, steel(), ctl);
    ASSERT_GT(a.shell_chunks.size(), 1u);
    for (std::size_t c = 0; c < a.shell_chunks.size(); ++c) {
      ShellChunkResult ra, rb;
      shell_force_chunk(a, a.shell_chunks[c], 1e-7, ra, true);
      shell_force_chunk(b, b.shell_chunks[c], 1e-7, rb, false);
      EXPECT_LE(test::ulp_distance(ra.dt_min, rb.dt_min), 2);
    }
    for (std::size_t i = 0; i < a.cfx.size(); ++i) {
      EXPECT_LE(test::ulp_distance(a.cfx[i], b.cfx[i]), 2) << i;
      EXPECT_LE(test::ulp_distance(a.cfz[i], b.cfz[i]), 2) << i;
    }
    for (std::size_t i = 0; i < a.rot.cmx.size(); ++i) {
      EXPECT_LE(test::ulp_distance(a.rot.cmx[i], b.rot.cmx[i]), 2) << i;
      EXPECT_LE(test::ulp_distance(a.rot.cmy[i], b.rot.cmy[i]), 2) << i;
    }
  }
}

// ---- the solver ---------------------------------------------------------------------------------

// Forces, moments, energies and dt bitwise identical for 1 and 2 threads over 100 cycles.
TEST(ShellSolver, SerialEqualsTwoThreadsBitwise) {
  JohnsonCookParams jc = jc_steel();
  jc.a = 3e6;  // yields at once: plastic lanes from the first cycles
  auto make = [&] {
    Model m = moving_plate(30, 20, jc, shell_control(1e-3));
    m.velocity_bcs.push_back(test::velocity_bc(
        "edge", kDofAll, test::nodes_where(m, [](double x, double, double) { return x == 0.0; }),
        {0.0, 0.0, 0.0}, kDofX));
    apply_velocity_bcs(m);
    return m;
  };
  Model m1 = make(), m2 = make();
  ASSERT_GT(m1.shell_chunks.size(), 2u);
  ASSERT_GT(m1.num_rot_chunks, 1u);
  ASSERT_GT(m1.num_node_chunks, 1u);
  Executor e1(1), e2(2);
  SolverOptions opt;
  opt.t_end = 1.0;
  Solver s1(m1, e1, opt), s2(m2, e2, opt);
  test::expect_lockstep(s1, s2, 100, [&](int c) {  // and the moments
    ASSERT_TRUE(same_bits(m1.rot.mx, m2.rot.mx)) << "cycle " << c;
    ASSERT_TRUE(same_bits(m1.rot.my, m2.rot.my)) << "cycle " << c;
    ASSERT_TRUE(same_bits(m1.rot.mz, m2.rot.mz)) << "cycle " << c;
  });
  EXPECT_TRUE(same_bits(m1.nodes.x, m2.nodes.x));
  EXPECT_TRUE(same_bits(m1.rot.wy, m2.rot.wy));
  EXPECT_TRUE(same_bits(m1.shells[0].state, m2.shells[0].state));
  EXPECT_GT(shell_max_plastic_strain(m1.shells[0], 17), 0.0);  // the state is not trivial
  EXPECT_EQ(s1.dt_limiting_part(), 0);
}

// A cortical shell skin on a trabecular brick core, sharing the core's surface nodes
// (translations from both, rotations from the shells), vibrating freely: stable over 10 000
// cycles with an energy error below 1 %.
TEST(ShellSolver, ShellSkinOnBrickCoreConservesEnergy) {
  ModelBuilder b;
  HexControl hc;
  hc.hourglass = {0.0, 0.05};
  const int core = b.add_part("core", "trabecular", ElasticParams::from_young(1000, 1e9, 0.3), hc);
  add_block(b, core, {0, 0, 0}, {0.08, 0.02, 0.02}, {16, 4, 4});
  const int skin = b.add_shell_part(
      "cortex", "cortical", ElasticParams::from_young(2000, 15e9, 0.3), shell_control(0.5e-3));
  EXPECT_EQ(add_skin(b, skin, core), 2u * (64 + 64 + 16));
  Model m = b.build();
  EXPECT_EQ(m.rot.size(), m.registry.parts[1].nodes.size());
  EXPECT_LT(m.rot.size(), m.num_nodes());  // the core's interior nodes have no rotations
  // a smooth field (as scenes/free_vibration.toml): stretch, bending and twist about the centre
  for (std::size_t i = 0; i < m.num_nodes(); ++i) {
    const double x = m.nodes.x[i] - 0.04, y = m.nodes.y[i] - 0.01, z = m.nodes.z[i] - 0.01;
    m.nodes.vx[i] = 20.0 * x;
    m.nodes.vy[i] = 10.0 * x - 40.0 * z;
    m.nodes.vz[i] = 10.0 * x + 40.0 * y;
  }
  Executor exec(1);
  SolverOptions opt;
  opt.t_end = 1.0;
  Solver s(m, exec, opt);
  s.step();
  const double e0 = s.energy().total;
  double e_max = 0.0;
  for (int c = 0; c < 10000; ++c) {
    s.step();
    if (c % 500 == 0) {
      const EnergyBalance eb = s.energy();
      e_max = std::max(e_max, eb.internal);
      ASSERT_LT(std::abs(eb.relative_error), 0.01) << "cycle " << c;
    }
  }
  const EnergyBalance eb = s.energy();
  EXPECT_LT(std::abs(eb.relative_error), 0.01);
  EXPECT_GT(e_max, 0.3 * e0);  // the motion strains the model
  double ekr = 0.0;            // the rotations carry kinetic energy too
  for (std::size_t d = 0; d < s.model().rot.size(); ++d)
    ekr += s.model().rot.wx[d] * s.model().rot.wx[d];
  EXPECT_GT(ekr, 0.0);
}

// ---- Johnson-Cook shells ------------------------------------------------------------------------

// A strip pulled slowly along x (free laterally: uniaxial stress): sigma_xx at every point
// follows A + B eps_p^n.
struct Strip {
  std::unique_ptr<Model> model;
  std::unique_ptr<Executor> exec;
  std::unique_ptr<Solver> solver;
};
Strip pulled_strip(const JohnsonCookParams& p, double speed) {
  ModelBuilder b;
  const int part = b.add_shell_part("strip", "jc", p, shell_control(1e-3));
  const int nx = 5;
  const std::vector<std::int32_t> ids =
      add_plate(b, part, {0, 0, 0}, {0.01, 0, 0}, {0, 0.002, 0}, nx, 1);
  Strip s;
  s.model = std::make_unique<Model>(b.build());
  Model& m = *s.model;
  VelocityBC right = test::velocity_bc("right", kDofX, {ids[nx], ids[2 * nx + 1]}, {speed, 0, 0});
  right.ramp_time = 20e-6;
  const auto all = test::nodes_where(m, [](double, double, double) { return true; });
  m.velocity_bcs = {test::velocity_bc("left", kDofX, {ids[0], ids[nx + 1]}), right,
                    test::velocity_bc("plane", kDofZ, all, {0, 0, 0}, kDofAll),
                    test::velocity_bc("pin", kDofY, {ids[0]})};  // no rigid motion along y
  apply_velocity_bcs(m);
  s.exec = std::make_unique<Executor>(1);
  SolverOptions opt;
  opt.t_end = 1.0;
  s.solver = std::make_unique<Solver>(m, *s.exec, opt);
  return s;
}

TEST(ShellJohnsonCook, UniaxialFlowStressFollowsHardening) {
  const JohnsonCookParams p = jc_steel();
  Strip s = pulled_strip(p, 1.0);
  const ShellGroup& g = s.model->shells[0];
  int checks = 0;
  for (int c = 0; c < 8000; ++c) {
    s.solver->step();
    if (c % 1000 != 999) continue;
    for (std::size_t e = 0; e < g.num_elem; ++e)
      for (int k = 0; k < g.control.nip; ++k) {
        const double eps = g.at(g.control.layout.eps + k, e);
        const double sxx = g.at(2 + 3 * k, e), syy = g.at(2 + 3 * k + 1, e);
        ASSERT_GT(eps, 1e-3);
        const double flow = p.a + p.b * std::pow(eps, p.n);
        EXPECT_NEAR(sxx, flow, 0.03 * flow) << "cycle " << c << " element " << e;
        EXPECT_LE(std::abs(syy), 0.03 * flow);
        ++checks;
      }
  }
  EXPECT_GT(checks, 100);
  EXPECT_GT(shell_max_plastic_strain(g, 2), 0.05);
}

// A Gauss point strained past the failure strain keeps the plastic strain and temperature it
// failed with while it is strained further at a high rate (0.05 per step: its return from zero
// stress yields every step, and without the freeze it kept adding plastic strain: the test
// fails then), and carries no stress.
TEST(ShellJohnsonCook, FailedPointKeepsItsFailureState) {
  JohnsonCookParams p = jc_steel(0.2);
  p.thermal = true;
  p.cv = 450.0;
  p.beta = 0.9;
  p.t_room = 293.0;
  p.t_melt = 1800.0;
  p.m = 1.0;
  ShellControl ctl;
  ctl.nip = 1;
  ctl.mod = shell_moduli(p);
  ctl.layout = shell_layout(p, 1, false);
  double st[kShellMaxState] = {};
  shell_initial_state(p, ctl.layout, st);
  const double dt = 1e-6, dxx = 5e4, dyy = -2.5e4;  // 1/s
  int steps = 0;
  while (shell_point_update(p, ctl, 0, st, dxx, dyy, 0.0, dt) == 0.0 && steps < 100) ++steps;
  ASSERT_LT(steps, 100);
  const double eps_fail = st[ctl.layout.eps], temp_fail = st[ctl.layout.temp];
  EXPECT_GE(eps_fail, 0.2);
  EXPECT_GT(temp_fail, p.t_room);
  for (int k = 0; k < 20; ++k) {
    EXPECT_EQ(shell_point_update(p, ctl, 0, st, dxx, dyy, 0.0, dt), 1.0);
    EXPECT_EQ(st[ctl.layout.eps], eps_fail);
    EXPECT_EQ(st[ctl.layout.temp], temp_fail);
    EXPECT_EQ(st[2], 0.0);
    EXPECT_EQ(st[3], 0.0);
  }
}

TEST(ShellJohnsonCook, ErosionRemovesFailedShells) {
  Strip s = pulled_strip(jc_steel(0.04), 1.0);
  Model& m = *s.model;
  const ShellGroup& g = m.shells[0];
  std::int64_t eroded = 0;
  int c = 0;
  for (; c < 8000 && eroded == 0; ++c) {
    s.solver->step();
    eroded = s.solver->energy().num_eroded;
  }
  ASSERT_GT(eroded, 0) << "no shell eroded";
  std::vector<double> eps_at_failure(g.num_elem, 0.0);  // of the shells eroded by now
  for (std::size_t e = 0; e < g.num_elem; ++e)
    if (!g.alive(e)) eps_at_failure[e] = shell_max_plastic_strain(g, e);
  for (int k = 0; k < 20; ++k) s.solver->step();
  const EnergyBalance eb = s.solver->energy();
  EXPECT_GT(eb.eroded, 0.0);
  std::int64_t dead = 0;
  for (std::size_t e = 0; e < g.num_elem; ++e) {
    if (g.alive(e)) continue;
    ++dead;
    EXPECT_GE(shell_max_plastic_strain(g, e), 0.04);
    if (eps_at_failure[e] > 0.0) {  // an eroded shell's state stays as it failed
      EXPECT_EQ(shell_max_plastic_strain(g, e), eps_at_failure[e]);
    }
    for (std::size_t k = 0; k < 4; ++k) {  // no forces, no moments
      const std::size_t i = g.corner_offset + k * g.num_pad + e;
      const std::size_t r = g.rot_corner_offset + k * g.num_pad + e;
      EXPECT_EQ(m.cfx[i], 0.0);
      EXPECT_EQ(m.cfy[i], 0.0);
      EXPECT_EQ(m.cfz[i], 0.0);
      EXPECT_EQ(m.rot.cmx[r] + m.rot.cmy[r] + m.rot.cmz[r], 0.0);
    }
    for (int k = 0; k < g.control.nip; ++k) EXPECT_EQ(g.at(2 + 3 * k, e), 0.0);
  }
  EXPECT_EQ(dead, eb.num_eroded);
}

// ---- bad input ----------------------------------------------------------------------------------

std::string build_error(const std::function<void(ModelBuilder&)>& f) {
  ModelBuilder b;
  try {
    f(b);
    b.build();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ShellInput, BadThicknessAndDegenerateShellsAreRefused) {
  auto quad = [](ModelBuilder& b, int part, std::array<std::array<double, 3>, 4> x,
                 std::int64_t id) {
    std::array<std::int32_t, 4> c{};
    for (std::size_t k = 0; k < 4; ++k) c[k] = b.add_node(x[k][0], x[k][1], x[k][2]);
    b.add_shell(part, c, id);
  };
  const std::array<std::array<double, 3>, 4> good{
      {{0, 0, 0}, {1e-2, 0, 0}, {1e-2, 1e-2, 0}, {0, 1e-2, 0}}};
  std::string e = build_error([&](ModelBuilder& b) {
    quad(b, b.add_shell_part("skin", "steel", steel(), shell_control(0.0)), good, 5);
  });
  EXPECT_NE(e.find("part 'skin'"), std::string::npos) << e;
  EXPECT_NE(e.find("thickness"), std::string::npos) << e;
  e = build_error([&](ModelBuilder& b) {  // collinear corners: zero area
    quad(b, b.add_shell_part("skin", "steel", steel(), shell_control(1e-3)),
         {{{0, 0, 0}, {1e-2, 0, 0}, {2e-2, 0, 0}, {3e-2, 0, 0}}}, 7);
  });
  EXPECT_NE(e.find("shell element 7 of part 'skin'"), std::string::npos) << e;
  EXPECT_NE(e.find("degenerate"), std::string::npos) << e;
  e = build_error([&](ModelBuilder& b) {  // a bow tie (inverted half)
    quad(b, b.add_shell_part("skin", "steel", steel(), shell_control(1e-3)),
         {{{0, 0, 0}, {1e-2, 1e-2, 0}, {1e-2, 0, 0}, {0, 1e-2, 0}}}, 8);
  });
  EXPECT_NE(e.find("shell element 8 of part 'skin'"), std::string::npos) << e;
  e = build_error([&](ModelBuilder& b) {
    const int p = b.add_shell_part("skin", "steel", steel(), shell_control(1e-3));
    const std::int32_t n0 = b.add_node(0, 0, 0), n1 = b.add_node(1e-2, 0, 0),
                       n2 = b.add_node(0, 1e-2, 0);
    b.add_shell(p, {n0, n1, n2, n2}, 9);
  });
  EXPECT_NE(e.find("shell element 9 of part 'skin' is degenerate"), std::string::npos) << e;
  e = build_error([&](ModelBuilder& b) {
    quad(b, b.add_shell_part("skin", "gel", OgdenParams{}, shell_control(1e-3)), good, 1);
  });
  EXPECT_NE(e.find("shells support the elastic and johnson_cook"), std::string::npos) << e;

  // a shell that collapses during a run stops it, naming the element and part
  ModelBuilder b;
  const int p = b.add_shell_part("skin", "steel", steel(), shell_control(1e-3));
  add_plate(b, p, {0, 0, 0}, {0.02, 0, 0}, {0, 0.01, 0}, 2, 1);
  Model m = b.build();
  Executor exec(1);
  SolverOptions opt;
  opt.t_end = 1.0;
  Solver s(m, exec, opt);
  s.step();
  for (std::int32_t k : {1, 4}) {  // nodes 1 and 4 onto node 0: the first shell has no area
    s.model().nodes.x[static_cast<std::size_t>(k)] = 0.0;
    s.model().nodes.y[static_cast<std::size_t>(k)] = 0.0;
  }
  try {
    s.step();
    FAIL() << "no failure";
  } catch (const SolverFailure& f) {
    EXPECT_NE(std::string(f.what()).find("shell element 1 (part 'skin') is degenerate"),
              std::string::npos)
        << f.what();
  }
}

// ---- scenes, contact surfaces, field output ---------------------------------------------------

// shell parts of every kind, tests/data/shells.toml
const std::string kShellScene = test::read_file(std::string(BLUNT_SOURCE_DIR) + "/tests/data/shells.toml");

TEST(ShellScene, PlateSkinAndMeshPartsAreBuilt) {
  const SceneSpec spec = read_scene_string(kShellScene, "shells.toml");
  ASSERT_EQ(spec.parts.size(), 4u);
  ASSERT_TRUE(spec.parts[1].shell);
  EXPECT_DOUBLE_EQ(spec.parts[1].shell->thickness, 1e-3);
  EXPECT_EQ(spec.parts[1].shell->points, 3);
  BuiltScene sc = build_scene(spec);
  Model& m = sc.model;
  ASSERT_EQ(m.shells.size(), 3u);
  EXPECT_EQ(m.shells[0].num_elem, 2u * (4 + 2 + 2));  // the skin of 2 x 2 x 1 hexahedra
  EXPECT_EQ(m.shells[1].num_elem, 8u);
  EXPECT_EQ(m.shells[2].num_elem, 1u);
  EXPECT_EQ(m.shells[2].ext_id[0], 77);
  EXPECT_EQ(m.num_elements(), 4u + 16u + 8u + 1u);
  EXPECT_EQ(m.shells[1].control.nip, 5);
  EXPECT_EQ(m.shells[1].control.hourglass.kappa_visc, 0.05);
  EXPECT_EQ(m.shells[0].control.hourglass.kappa_stiff, 0.05);  // the shells' default
  EXPECT_TRUE(std::holds_alternative<JohnsonCookParams>(m.shells[1].material));
  // the skin shares the core's nodes, facing outwards
  const ShellSurface skin = shell_part_surface(m, 1);
  EXPECT_DOUBLE_EQ(skin.thickness, 1e-3);
  ASSERT_EQ(skin.quads.size(), 16u);
  for (const auto& q : skin.quads) {
    double c[3] = {0, 0, 0};
    for (std::int32_t n : q) {
      EXPECT_TRUE(std::binary_search(m.registry.parts[0].nodes.begin(),
                                     m.registry.parts[0].nodes.end(), n));
      c[0] += 0.25 * m.nodes.x[static_cast<std::size_t>(n)];
      c[1] += 0.25 * m.nodes.y[static_cast<std::size_t>(n)];
      c[2] += 0.25 * m.nodes.z[static_cast<std::size_t>(n)];
    }
    double x[4], y[4], z[4];
    for (std::size_t k = 0; k < 4; ++k) {
      x[k] = m.nodes.x[static_cast<std::size_t>(q[k])];
      y[k] = m.nodes.y[static_cast<std::size_t>(q[k])];
      z[k] = m.nodes.z[static_cast<std::size_t>(q[k])];
    }
    ShellFrame<double> f;
    shell_frame(x, y, z, f);
    const double out = f.e3.x * (c[0] - 0.01) + f.e3.y * (c[1] - 0.01) + f.e3.z * (c[2] - 0.005);
    EXPECT_GT(out, 0.0);
  }
  EXPECT_THROW(shell_part_surface(m, 0), std::invalid_argument);
  EXPECT_FALSE(is_shell_part(m, 0));
  // the fixed edge holds its rotations; the plate moves at 1 m/s
  int fixed = 0;
  for (std::size_t d = 0; d < m.rot.size(); ++d) fixed += m.rot.fixed[d] == kDofAll;
  EXPECT_EQ(fixed, 3);
  Executor exec(2);
  Solver s(m, exec, sc.options);
  while (!s.finished()) s.step();
  EXPECT_GT(s.energy().internal, 0.0);
  EXPECT_GT(s.energy().kinetic, 0.0);
}

TEST(ShellScene, BadShellPartsNameFileLineAndKey) {
  auto err = [](const std::string& text) {
    try {
      read_scene_string(text, "bad.toml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  using test::with;
  const int line = test::line_of(kShellScene, "thickness = \"0.5 mm\"");
  std::string e = err(with(kShellScene, "thickness = \"0.5 mm\"\n", ""));
  EXPECT_NE(e.find("bad.toml:"), std::string::npos) << e;
  EXPECT_NE(e.find("parts.plate.thickness: missing required key"), std::string::npos) << e;
  e = err(with(kShellScene, "thickness = \"0.5 mm\"", "thickness = \"0.5 m/s\""));
  EXPECT_NE(e.find("bad.toml:" + std::to_string(line)), std::string::npos) << e;
  EXPECT_NE(e.find("is a velocity"), std::string::npos) << e;
  e = err(with(kShellScene, "thickness = \"0.5 mm\"", "thickness = \"0.5 mm\"\nthicknes = 2"));
  EXPECT_NE(e.find("parts.plate.thicknes"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
  e = err(with(kShellScene, "thickness = \"0.5 mm\"", "thickness = \"0 mm\""));
  EXPECT_NE(e.find("parts.plate.thickness: must be positive"), std::string::npos) << e;
  e = err(with(kShellScene, "skin = \"core\"", "skin = \"plate\""));
  EXPECT_NE(e.find("parts.cortex.skin: unknown part 'plate'"), std::string::npos) << e;
  e = err(with(kShellScene, "integration_points = 3", "integration_points = 9"));
  EXPECT_NE(e.find("parts.cortex.integration_points: must be 1 to 5"), std::string::npos) << e;
  e = err(with(kShellScene, "integration_points = 3",
               "integration_points = 3\nbulk_viscosity = { quadratic = 1.5 }"));
  EXPECT_NE(e.find("shell parts have no bulk viscosity"), std::string::npos) << e;
  e = err(with(kShellScene, "element = \"shell\"\nthickness = \"2 mm\"",
               "element = \"plate\"\nthickness = \"2 mm\""));
  EXPECT_NE(e.find("parts.flap.element: unknown element type 'plate'"), std::string::npos) << e;
  e = err(with(kShellScene, "rotations = \"xyz\"", "rotations = \"xw\""));
  EXPECT_NE(e.find("boundary[0].rotations"), std::string::npos) << e;
  // a degenerate quad in a mesh: the build names the element, the part and the part's line
  const std::string flat = with(kShellScene, "[903, 10, 10, 50]", "[903, 20, 0, 50]");
  try {
    build_scene(read_scene_string(flat, "bad.toml"));
    FAIL() << "no error";
  } catch (const InputError& x) {
    const std::string w = x.what();
    EXPECT_NE(w.find("bad.toml:" + std::to_string(test::line_of(flat, "[parts.flap]"))),
              std::string::npos)
        << w;
    EXPECT_NE(w.find("shell element 77 of part 'flap'"), std::string::npos) << w;
  }
}

// Stress histories of shells: a steel plate in the y-z plane (normal x) whose nodes all move
// with v_z = a z, so that every shell is stretched along z at the rate a with the y strain held:
// the mean stress (N / t) in global components is the plane-stress state
// sigma_zz = E / (1 - nu^2) eps, sigma_yy = nu sigma_zz, eps = ln(1 + a t), nothing else. An
// element set over the plate and a brick beside it takes both element kinds.
TEST(ShellOutput, StressHistoryOfAShellSetIsTheMembraneStressInGlobalAxes) {
  const std::string scene = R"(
[scene]
title = "shell stress history"
[run]
end_time = "0.2 ms"
[materials.steel]
model = "elastic"
density = "7800 kg/m^3"
young_modulus = "200 GPa"
poisson_ratio = 0.3
[parts.plate]
material = "steel"
element = "shell"
thickness = "1 mm"
plate = { origin = ["0 mm", "0 mm", "0 mm"], edge1 = ["0 mm", "100 mm", "0 mm"], edge2 = ["0 mm", "0 mm", "100 mm"], divisions = [4, 4] }
[parts.brick]
material = "steel"
block = { origin = ["200 mm", "0 mm", "0 mm"], size = ["10 mm", "10 mm", "10 mm"], divisions = [1, 1, 1] }
[node_sets.plate_all]
part = "plate"
all = true
[element_sets.plate]
part = "plate"
[element_sets.upper]
part = ["plate", "brick"]
box = { min = ["-1 m", "-1 m", "50 mm"], max = ["1 m", "1 m", "1 m"] }
[[boundary]]
node_set = "plate_all"
type = "velocity"
gradient = [["0 1/s", "0 1/s", "0 1/s"], ["0 1/s", "0 1/s", "0 1/s"], ["0 1/s", "0 1/s", "0.5 1/s"]]
origin = ["0 mm", "0 mm", "0 mm"]
rotations = "xyz"
[[history]]
quantity = "stress"
element_set = "plate"
components = "xx yy zz xy yz zx"
)";
  BuiltScene sc = build_scene(read_scene_string(scene, "shell_history.toml"));
  Model& m = sc.model;
  // the sets: every shell of the plate; the upper half of it (centroids above z = 50 mm) and
  // the brick (its centroid at z = 5 mm is below: not taken)
  ASSERT_EQ(m.registry.element_sets.size(), 2u);
  EXPECT_EQ(m.registry.element_sets[0].elems.size(), 16u);
  EXPECT_EQ(m.registry.element_sets[1].elems.size(), 8u);
  for (const ElementRef& r : m.registry.element_sets[0].elems) EXPECT_EQ(r.group, -1);
  Executor exec(1);
  Solver s(m, exec, sc.options);
  HistoryRecorder hist;
  for (const HistoryProbe& p : sc.probes) hist.add_probe(p);
  const int c_zz = hist.column("plate.szz"), c_yy = hist.column("plate.syy");
  ASSERT_GE(c_zz, 0);
  ASSERT_GE(c_yy, 0);
  while (!s.finished()) s.step();
  hist.sample(s);
  const std::size_t row = hist.num_rows() - 1;
  const double t = hist.at(row, static_cast<std::size_t>(hist.column("time")));
  ASSERT_GT(t, 0.19e-3);
  const double e = 200e9, nu = 0.3, eps = std::log1p(0.5 * t);
  const double szz = e / (1.0 - nu * nu) * eps;
  EXPECT_NEAR(hist.at(row, static_cast<std::size_t>(c_zz)), szz, 2e-3 * szz);
  EXPECT_NEAR(hist.at(row, static_cast<std::size_t>(c_yy)), nu * szz, 2e-3 * szz);
  for (const char* other : {"plate.sxx", "plate.sxy", "plate.syz", "plate.szx"})
    EXPECT_NEAR(hist.at(row, static_cast<std::size_t>(hist.column(other))), 0.0, 1e-6 * szz)
        << other;
}

TEST(ShellOutput, FieldOutputWritesQuads) {
  BuiltScene sc = build_scene(read_scene_string(kShellScene, "shells.toml"));
  Executor exec(1);
  Solver s(sc.model, exec, sc.options);
  for (int c = 0; c < 5; ++c) s.step();
  test::TempDir dir("blunt_shell_fields");
  FieldOptions fo;
  fo.dir = dir.path().string();
  FieldWriter w(sc.model, fo);
  w.write(s);
  EXPECT_EQ(w.num_cells(), 4u);
  EXPECT_EQ(w.num_shells(), 16u + 8u + 1u);
  const std::string xmf = test::read_file(w.xmf_path());
  EXPECT_NE(xmf.find("TopologyType=\"Quadrilateral\" NumberOfElements=\"25\""), std::string::npos)
      << xmf;
  EXPECT_NE(xmf.find("/shell/stress"), std::string::npos);
  const h5::File mesh = h5::File::open(w.mesh_path());
  const std::vector<std::int32_t> conn =
      mesh.open_dataset("shell/connectivity").read2<std::int32_t>();
  ASSERT_EQ(conn.size(), 4u * 25u);
  const std::vector<std::int64_t> ids = mesh.open_dataset("shell/element_id").read<std::int64_t>();
  EXPECT_EQ(ids.back(), 77);
  const h5::File frame = h5::File::open(w.frame_path(0));
  const std::vector<double> st = frame.open_dataset("shell/stress").read2<double>();
  ASSERT_EQ(st.size(), 6u * 25u);
  double smax = 0.0;
  for (double v : st) smax = std::max(smax, std::abs(v));
  EXPECT_GT(smax, 0.0);
}

}  // namespace
}  // namespace blunt
