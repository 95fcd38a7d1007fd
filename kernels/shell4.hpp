// kernels/shell4.hpp -- the Belytschko-Lin-Tsay 4-node shell: corotational frame, one-point
// in-plane integration, Gauss points through the thickness, plane-stress elasticity and
// Johnson-Cook plasticity, assumed-strain transverse shear, Belytschko-Tsay hourglass control,
// nodal forces and moments and the element time step. One element, or one per SIMD lane.
//
// Sources: T. Belytschko, J.I. Lin, C.S. Tsay, "Explicit algorithms for the nonlinear dynamics of
// shells", CMAME 42 (1984) 225-251; T. Belytschko, C.S. Tsay, "A stabilization procedure for the
// quadrilateral plate element with one-point quadrature", IJNME 19 (1983) 405-419; J.O. Hallquist,
// LS-DYNA Theory Manual (2006), Sec. 7 (Belytschko-Lin-Tsay shell) and its hourglass control;
// K.J. Bathe, E.N. Dvorkin, IJNME 21 (1985) 367-383 (the edge shear strains); J.C. Simo,
// T.J.R. Hughes, Computational Inelasticity (1998), Sec. 3.4 (the plane-stress return).
// The equations below are written out and checked by this project (tests/shell_test.cpp).
//
// Units: m, s, kg, N, Pa; angular velocities rad/s, moments N m.
//
// Frame. Nodes 0..3 (counter-clockwise about the normal), x_I at t_n. The normal at the centre is
// the normalised cross product of the diagonals, e3 = (x2 - x0) x (x3 - x1) / |...|, e1 the side
// 0->1 projected onto the plane and normalised, e2 = e3 x e1. The element area is
// A = |(x2 - x0) x (x3 - x1)| / 2 (the projected area: exact for flat elements, warping is not
// corrected). Local coordinates (x^, y^) of the nodes relative to node 0; local velocities
// v^ = (e1.v, e2.v, e3.v), local angular velocities (e1.w, e2.w); the drilling rotation about e3
// has no stiffness (as in BLT).
//
// Kinematics (BLT, Mindlin): the velocity at height z above the mid-surface is v^ = v^m - z e3 x w,
// so at the centre, with B1_I = dN_I/dx^, B2_I = dN_I/dy^ (one-point, 1/(2A) times y^24, y^31,
// y^42, y^13 and x^42, x^13, x^24, x^31):
//   membrane      d_xx = sum B1 v^x,  d_yy = sum B2 v^y,  2 d_xy = sum (B2 v^x + B1 v^y)
//   curvature     k_xx = sum B1 w^y,  k_yy = -sum B2 w^x, 2 k_xy = sum (B2 w^y - B1 w^x)
//   at point z    d(z) = d + z k
//   transverse shear gamma = grad w^z + psi, psi = (w^y, -w^x), from the covariant shear strains
//   of the four edges at their midpoints (Bathe-Dvorkin): gamma_A = 1/2 (v^z_1 - v^z_0) +
//   1/2 (psi_0 + psi_1) . g_A with g_A = (x^_1 - x^_0) / 2 (likewise B: 1->2, C: 3->2, D: 0->3),
//   gamma_xi = (gamma_A + gamma_C) / 2, gamma_eta = (gamma_B + gamma_D) / 2, turned Cartesian
//   with the Jacobian at the centre. For a parallelogram this is exactly BLT's one-point shear; on
//   other shapes it differs by a term in the element's taper and makes the element pass the
//   constant-curvature (Kirchhoff) patch test on distorted flat meshes, where BLT's one-point
//   shear locks (the idea of the Belytschko-Wong-Chiang improvement of BLT).
//
// Stress. Corotational: the stress is kept in the element frame (no rotation needed for the
// motion of the normal). In the plane, the frame follows side 0->1 rather than the material, so
// each cycle the in-plane stress (and the in-plane vectors below) is turned by the material spin
// w_z = 1/2 (dv^y/dx^ - dv^x/dy^) (Hughes-Winget, exactly orthogonal) minus the frame's own
// rotation since the last cycle (from side 0->1 at t_{n-1} = side at t_n - dt v_01, exact): the
// in-plane update is then objective, and a patch of distorted elements keeps a uniform stress.
// Plane stress (sigma_zz = 0) at each of nip Gauss points z_k = zeta_k t / 2 (Gauss-Legendre,
// 1 to 5 points, default 5; the thickness t is constant: LS-DYNA's default ISTUPD = 0):
//   elastic       sigma += dt (lambda_ps tr d I + 2 G d),  lambda_ps = 2 lambda G / (lambda + 2 G)
//   Johnson-Cook  the same elastic predictor, then the plane-stress return of Simo & Hughes: in
//                 the basis a1 = (s_xx + s_yy)/sqrt 2, a2 = (s_yy - s_xx)/sqrt 2, a3 = s_xy the
//                 return is diagonal, a1 /(1 + E dg / (3 (1 - nu))), a2, a3 /(1 + 2 G dg), and
//                 the plastic multiplier dg solves phi(dg) = q(dg) - sig_y(eps_p + 2/3 dg q(dg)) =
//                 0 (q the von Mises stress, sig_y of kernels/materials/johnson_cook.hpp with the
//                 equivalent strain rate); phi is strictly decreasing in dg, so the root is
//                 bracketed by [0, (q_trial / sig_y - 1) 3 (1 - nu) / E] and found per lane by
//                 Newton's method safeguarded by bisection (no per-lane branch: a batch stops
//                 when all its lanes have converged). A point whose plastic strain reaches the
//                 failure strain carries no stress from then on; the element erodes (no forces,
//                 no time-step limit) once `fail_points` of its nip points have failed (default:
//                 a majority, 3 of 5).
//   transverse    tau += dt kappa G gamma (kappa = 5/6, elastic for both materials; it does not
//                 enter the yield function)
// Resultants: N = int sigma dz, M = int z sigma dz (Gauss), Q = t tau; the nodal forces and
// moments are the conjugates of the internal power A (N : d + M : k + Q . gamma), so that
// e_int += dt A (N_mid : d + M_mid : k + Q_mid . gamma) is exactly the work of the forces
// (mid = the mean of the stresses before and after the update).
//
// Hourglass control (Belytschko-Tsay 1983): the mode vector h = (1, -1, 1, -1) made orthogonal to
// the linear fields, g_I = h_I - (h . x^) B1_I - (h . y^) B2_I, gives five hourglass rates:
// membrane q_m = sum g v^x, sum g v^y; bending q_b = sum g w^x, sum g w^y; and the w mode
// q_w = sum g v^z + 1/2 sum g_I r_I . psi_I (r_I the node from the centroid). The psi term (this
// project's) makes q_w vanish for every Kirchhoff field of constant curvature, so that the
// hourglass control does not resist the patch test's bending. Generalised forces Q = c q + Q_s,
// nodal forces and moments -g_I Q (the w mode also -1/2 g_I r_I Q_w on psi), and the power Q . q:
//   stiffness  Q_s += dt k q:  k_m = r E t A BB / 8, k_w = r kappa G t^3 BB / 12,
//              k_b = r E t^3 A BB / 192 (Hallquist), BB = sum (B1^2 + B2^2)
//   viscous    c_m = c_w = r / 4 rho c t sqrt(A) (the hexahedron's r/4 rho c V^2/3 with V^2/3 ->
//              t sqrt(A): the same damping per unit mass), c_b = c_m alpha (alpha: the rotary
//              inertia's factor, below)
// with r the part's coefficient (HourglassParams: kappa_stiff or kappa_visc; default stiffness
// 0.05 for shells). Q_s is kept in the element frame and turned with the stress.
//
// Time step: dt = phi L_s / c with L_s = A / (longest side) (LS-DYNA's shell length),
// c = sqrt(E / (rho (1 - nu^2))) and phi = 1 / sqrt(1 + nu): the one-point quadrilateral's
// breathing mode (both in-plane stretches in phase) has the frequency 2 c sqrt(1 + nu) / L_s for
// a square, so L_s / c alone exceeds the critical step for nu > 0.235 at the usual safety 0.9.
// The rotational inertia (engine/model.cpp) is lumped as I = m alpha, alpha = max(t^2 / 12, A / 4)
// per element corner: the physical rotary inertia, raised for thin elements so that the
// rotational dofs do not limit the step (the scaling used with BLT since Key & Beisinger; the
// factor is this project's). The stiffest rotational mode is the transverse shear of a free
// element (all its fibres turning one way against the deflection), omega^2 = 4 kappa G / rho
// (|B|^2 + 1 / (4 alpha)); it stays below the breathing mode's 4 E / ((1 - nu) rho L_s^2) for every
// nu >= 0 with alpha = A / 4 (A / 8 is not enough at nu = 0). The eigenvalue test in
// tests/shell_test.cpp checks the step against the assembled, free, lumped mesh.
#pragma once

#include "kernels/hourglass.hpp"
#include "kernels/materials/elastic.hpp"
#include "kernels/materials/johnson_cook.hpp"
#include "kernels/math.hpp"
#include "kernels/tensor.hpp"

namespace blunt {

inline constexpr int kShellMaxPoints = 5;
// transverse shear (2), in-plane stress per point (3 x 5), Johnson-Cook plastic strain and
// temperature per point (2 x 5), alive (1), stiffness hourglass (5)
inline constexpr int kShellMaxState = 2 + 3 * kShellMaxPoints + 2 * kShellMaxPoints + 1 + 5;

// Plane-stress elastic constants of a shell part (computed once per part).
struct ShellModuli {
  double young = 0.0;    // E, Pa
  double poisson = 0.0;  // nu
  double shear = 0.0;    // G, Pa
  double lam_ps = 0.0;   // plane-stress Lame constant 2 lambda G / (lambda + 2 G), Pa
  double density = 0.0;  // kg/m^3
  double c = 0.0;        // plate wave speed sqrt(E / (rho (1 - nu^2))), m/s
};

// Where an element's values live in its state (values per element, `count` in all):
//   0, 1               transverse shear stress tau_zx, tau_yz (element frame), Pa
//   2 + 3 k + 0, 1, 2  in-plane stress xx, yy, xy at Gauss point k (element frame), Pa
//   eps + k            Johnson-Cook equivalent plastic strain at point k (-1: none)
//   temp + k           Johnson-Cook temperature at point k, K (thermal only; -1: none)
//   alive              1, or 0 once eroded (-1: the material does not erode)
//   hg + 0..4          stiffness hourglass forces Q_s: membrane x, y (N), w (N), bending x, y
//                      (N m), element frame (-1: viscous form, not stored)
struct ShellLayout {
  int count = 0;
  int eps = -1, temp = -1, alive = -1, hg = -1;
};

struct ShellControl {
  double dt = 0.0;         // s, time since the previous force evaluation
  double thickness = 0.0;  // m
  int nip = 5;             // Gauss points through the thickness, 1..kShellMaxPoints
  double shear_factor = 5.0 / 6.0;
  HourglassParams hourglass{0.0, 0.05};
  int fail_points = 0;     // Johnson-Cook: failed points that erode the element (0: a majority,
                           // resolved by ModelBuilder::build)
  double dt_factor = 1.0;  // 1 / sqrt(1 + nu)
  ShellModuli mod;
  ShellLayout layout;
};

// Gauss-Legendre points and weights on [-1, 1] (weights sum to 2).
BLUNT_HD inline void shell_gauss_point(int nip, int k, double& zeta, double& w) {
  zeta = 0.0;
  w = 2.0;
  switch (nip) {
    case 2:
      zeta = k == 0 ? -0.57735026918962576451 : 0.57735026918962576451;
      w = 1.0;
      break;
    case 3: {
      const double z[3] = {-0.77459666924148337704, 0.0, 0.77459666924148337704};
      const double ww[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
      zeta = z[k];
      w = ww[k];
      break;
    }
    case 4: {
      const double z[4] = {-0.86113631159405257522, -0.33998104358485626480, 0.33998104358485626480,
                           0.86113631159405257522};
      const double ww[4] = {0.34785484513745385737, 0.65214515486254614263, 0.65214515486254614263,
                            0.34785484513745385737};
      zeta = z[k];
      w = ww[k];
      break;
    }
    case 5: {
      const double z[5] = {-0.90617984593866399280, -0.53846931010568309104, 0.0,
                           0.53846931010568309104, 0.90617984593866399280};
      const double ww[5] = {0.23692688505618908751, 0.47862867049936646804, 0.56888888888888888889,
                            0.47862867049936646804, 0.23692688505618908751};
      zeta = z[k];
      w = ww[k];
      break;
    }
    default:
      break;
  }
}

// Plane-stress constants from the Lame constants and the density.
inline ShellModuli shell_moduli_lame(double lambda, double mu, double rho) {
  ShellModuli m;
  m.young = mu * (3.0 * lambda + 2.0 * mu) / (lambda + mu);
  m.poisson = lambda / (2.0 * (lambda + mu));
  m.shear = mu;
  m.lam_ps = 2.0 * lambda * mu / (lambda + 2.0 * mu);
  m.density = rho;
  m.c = ::sqrt(m.young / (rho * (1.0 - m.poisson * m.poisson)));
  return m;
}
inline ShellModuli shell_moduli(const ElasticParams& p) {
  return shell_moduli_lame(p.lambda, p.mu, p.density);
}
inline ShellModuli shell_moduli(const JohnsonCookParams& p) {
  return shell_moduli_lame(p.bulk - 2.0 / 3.0 * p.shear, p.shear, p.density);
}

// The state layout of an element of nip points (stiff: the stiffness hourglass form).
inline ShellLayout shell_layout(const ElasticParams&, int nip, bool stiff) {
  ShellLayout l;
  l.count = 2 + 3 * nip;
  if (stiff) {
    l.hg = l.count;
    l.count += 5;
  }
  return l;
}
inline ShellLayout shell_layout(const JohnsonCookParams& p, int nip, bool stiff) {
  ShellLayout l;
  l.count = 2 + 3 * nip;
  l.eps = l.count;
  l.count += nip;
  if (p.thermal) {
    l.temp = l.count;
    l.count += nip;
  }
  l.alive = l.count++;
  if (stiff) {
    l.hg = l.count;
    l.count += 5;
  }
  return l;
}

// Whether a material has a shell formulation (the others are rejected when a model is built).
template <class Mat>
inline constexpr bool kShellMaterial = false;
template <>
inline constexpr bool kShellMaterial<ElasticParams> = true;
template <>
inline constexpr bool kShellMaterial<JohnsonCookParams> = true;

// Initial state values of an element (count values).
inline void shell_initial_state(const ElasticParams&, const ShellLayout& l, double* s) {
  for (int i = 0; i < l.count; ++i) s[i] = 0.0;
}
inline void shell_initial_state(const JohnsonCookParams& p, const ShellLayout& l, double* s) {
  for (int i = 0; i < l.count; ++i) s[i] = 0.0;
  for (int k = 0; l.temp >= 0 && k < (l.alive - l.temp); ++k) s[l.temp + k] = p.t_room;
  s[l.alive] = 1.0;
}

// Plane-stress radial return of a Johnson-Cook trial stress (s_xx, s_yy, s_xy, in place); updates
// eps_p and temp. See the header comment.
template <class T>
BLUNT_HD inline void jc_plane_stress_return(const JohnsonCookParams& p, const ShellModuli& m,
                                            T& sxx, T& syy, T& sxy, T& eps_p, const T& eps_rate,
                                            T& temp) {
  using namespace blunt::math;
  const T r2(0.70710678118654752440);
  const T a1 = r2 * (sxx + syy), a2 = r2 * (syy - sxx), a3 = sxy;
  const T w1 = T(0.5) * a1 * a1, w2 = fma(T(1.5) * a2, a2, T(3) * a3 * a3);
  const T q = sqrt(w1 + w2);
  const T rate = jc_rate_factor(p, eps_rate);
  const T therm = jc_thermal_factor(p, temp);
  const T scale = rate * therm;
  T h0, dh0;
  jc_hardening(p, eps_p, h0, dh0);
  const T sig0 = h0 * scale;
  const auto yielding = q > sig0;
  const double c1 = m.young / (3.0 * (1.0 - m.poisson)), c2 = 2.0 * m.shear;
  const T qs = max(q, T(1e-30));  // why: no 0/0 in idle lanes
  T lo(0);
  T hi = max((qs / max(sig0, T(1e-30)) - T(1)) * T(1.0 / c1), T(0));
  // start: the linearised return where the lane has yielded before, else the upper bound (the
  // slope of eps_p^n is unbounded at 0)
  const T slope0 = (T(c1) * w1 + T(c2) * w2) / qs + T(2.0 / 3.0) * dh0 * scale * q;
  T d = select(eps_p > T(1e-12), (q - sig0) / slope0, hi);
  d = min(max(d, lo), hi);
  // a batch-wide test: where no lane yields the return is not run (every lane's d is 0 below
  // anyway, so the bits are the same). Why: the cortical shells of the HUByx-like thorax are
  // elastic nearly everywhere, and the loop's one iteration there costs an exp, a log, a square
  // root and three divisions per point (BM_ShellForceJC)
  const bool some_yield = any(yielding);
  for (int it = 0; some_yield && it < 30; ++it) {
    const T u1 = T(1) / (T(1) + T(c1) * d), u2 = T(1) / (T(1) + T(c2) * d);
    const T se = max(sqrt(w1 * u1 * u1 + w2 * u2 * u2), T(1e-30));
    const T dse = -(T(c1) * w1 * u1 * u1 * u1 + T(c2) * w2 * u2 * u2 * u2) / se;
    T h, dh;
    jc_hardening(p, eps_p + T(2.0 / 3.0) * d * se, h, dh);
    const T phi = se - h * scale;
    const T dphi = dse - dh * scale * T(2.0 / 3.0) * (se + d * dse);
    const auto above = phi > T(0);
    lo = select(above, d, lo);
    hi = select(above, hi, d);
    T dn = d - phi / dphi;
    dn = select((dn > lo) & (dn < hi), dn, T(0.5) * (lo + hi));
    const T step = abs(dn - d);
    d = dn;
    // a batch-wide test: the step moves the stress by less than 1e-13 of itself on every lane
    if (all(T(c2) * step <= T(1e-13) * (T(1) + T(c2) * d))) break;
  }
  d = select(yielding, d, T(0));
  const T u1 = T(1) / (T(1) + T(c1) * d), u2 = T(1) / (T(1) + T(c2) * d);
  const T se = sqrt(w1 * u1 * u1 + w2 * u2 * u2);
  sxx = r2 * (a1 * u1 - a2 * u2);
  syy = r2 * (a1 * u1 + a2 * u2);
  sxy = a3 * u2;
  const T dep = T(2.0 / 3.0) * d * se;
  eps_p = eps_p + dep;
  if (p.thermal) {  // a per-material switch
    T h, dh;
    jc_hardening(p, eps_p, h, dh);
    temp = temp + T(p.beta / (p.density * p.cv)) * (h * scale) * dep;
  }
}

// The stress update at Gauss point k from the in-plane strain rate (d_xx, d_yy, tensor d_xy) of
// that point; the rotated stress is in s already. Returns 1 where the point has failed, else 0.
template <class T>
BLUNT_HD inline T shell_point_update(const ElasticParams&, const ShellControl& ctl, int k, T* s,
                                     const T& dxx, const T& dyy, const T& dxy, const T& dt) {
  T* sk = s + 2 + 3 * k;
  const T lt = T(ctl.mod.lam_ps) * (dxx + dyy);
  const T g2(2.0 * ctl.mod.shear);
  sk[0] = sk[0] + dt * (lt + g2 * dxx);
  sk[1] = sk[1] + dt * (lt + g2 * dyy);
  sk[2] = sk[2] + dt * (g2 * dxy);
  return T(0);
}

template <class T>
BLUNT_HD inline T shell_point_update(const JohnsonCookParams& p, const ShellControl& ctl, int k,
                                     T* s, const T& dxx, const T& dyy, const T& dxy, const T& dt) {
  using namespace blunt::math;
  T* sk = s + 2 + 3 * k;
  const T lt = T(ctl.mod.lam_ps) * (dxx + dyy);
  const T g2(2.0 * ctl.mod.shear);
  T sxx = sk[0] + dt * (lt + g2 * dxx);
  T syy = sk[1] + dt * (lt + g2 * dyy);
  T sxy = sk[2] + dt * (g2 * dxy);
  // equivalent strain rate with the incompressible thickness rate d_zz = -(d_xx + d_yy)
  const T dzz = -(dxx + dyy);
  const T eps_rate = sqrt(T(2.0 / 3.0) * (dxx * dxx + dyy * dyy + dzz * dzz + T(2) * dxy * dxy));
  T& eps_p = s[ctl.layout.eps + k];
  T temp = ctl.layout.temp >= 0 ? s[ctl.layout.temp + k] : T(p.t_room);
  const T eps_old = eps_p, temp_old = temp;
  jc_plane_stress_return(p, ctl.mod, sxx, syy, sxy, eps_p, eps_rate, temp);
  // a failed point, or any point of an eroded shell, keeps the state it failed with (its return
  // from zero stress would go on adding plastic strain; kernels/materials/johnson_cook.hpp)
  const auto frozen = (eps_old >= T(p.eps_fail)) | (s[ctl.layout.alive] <= T(0));
  eps_p = select(frozen, eps_old, eps_p);
  temp = select(frozen, temp_old, temp);
  if (ctl.layout.temp >= 0) s[ctl.layout.temp + k] = temp;
  const T failed = jc_failed(p, eps_p);
  const T keep = (T(1) - failed) * s[ctl.layout.alive];
  sk[0] = keep * sxx;
  sk[1] = keep * syy;
  sk[2] = keep * sxy;
  return failed;
}

// The corotational frame of a quadrilateral and its area (see the header comment).
template <class T>
struct ShellFrame {
  Vec3<T> e1, e2, e3;
  T area;  // m^2
};

template <class T>
BLUNT_HD inline void shell_frame(const T* x, const T* y, const T* z, ShellFrame<T>& f) {
  using namespace blunt::math;
  const Vec3<T> d31{x[2] - x[0], y[2] - y[0], z[2] - z[0]};
  const Vec3<T> d42{x[3] - x[1], y[3] - y[1], z[3] - z[1]};
  const Vec3<T> n = cross(d31, d42);
  const T nn = sqrt(dot(n, n));
  f.area = T(0.5) * nn;
  f.e3 = (T(1) / select(nn > T(0), nn, T(1))) * n;  // why: no 0/0 in degenerate lanes
  const Vec3<T> r21{x[1] - x[0], y[1] - y[0], z[1] - z[0]};
  const Vec3<T> p = r21 - dot(r21, f.e3) * f.e3;
  const T pl = sqrt(dot(p, p));
  f.e1 = (T(1) / select(pl > T(0), pl, T(1))) * p;
  f.e2 = cross(f.e3, f.e1);
}

template <class T>
struct ShellNodes {
  T x[4], y[4], z[4];     // positions x_n, m
  T vx[4], vy[4], vz[4];  // velocities v_{n-1/2}, m/s
  T wx[4], wy[4], wz[4];  // angular velocities at t_{n-1/2}, rad/s
};

template <class T>
struct ShellOutput {
  T fx[4], fy[4], fz[4];  // nodal forces, N
  T mx[4], my[4], mz[4];  // nodal moments, N m
  T area;                 // m^2 (<= 0: degenerate)
  T dt;                   // stable time step estimate, s
};

// The complete update of one element (or one per lane): s holds ctl.layout.count state values
// (updated in place), e_int and e_hg the element's internal and hourglass energies (J).
// Degenerate lanes (area <= 0 or NaN) compute with A replaced by 1; the caller flags them from
// the returned area and time step.
template <class T, class Mat>
BLUNT_HD BLUNT_FORCE_INLINE void shell4_update(const ShellNodes<T>& nd, const Mat& mat,
                                               const ShellControl& ctl, T* s, T& e_int, T& e_hg,
                                               ShellOutput<T>& out) {
  using namespace blunt::math;
  const T dt(ctl.dt);
  const double th = ctl.thickness;

  // 1. frame, local coordinates, B at the centre
  ShellFrame<T> fr;
  shell_frame(nd.x, nd.y, nd.z, fr);
  const T area = fr.area;
  const T area_s = select(area > T(0), area, T(1));
  T xl[4], yl[4];
  xl[0] = T(0);
  yl[0] = T(0);
  for (int i = 1; i < 4; ++i) {
    const Vec3<T> r{nd.x[i] - nd.x[0], nd.y[i] - nd.y[0], nd.z[i] - nd.z[0]};
    xl[i] = dot(fr.e1, r);
    yl[i] = dot(fr.e2, r);
  }
  const T inv2a = T(0.5) / area_s;
  const T b1[4] = {(yl[1] - yl[3]) * inv2a, (yl[2] - yl[0]) * inv2a, (yl[3] - yl[1]) * inv2a,
                   (yl[0] - yl[2]) * inv2a};
  const T b2[4] = {(xl[3] - xl[1]) * inv2a, (xl[0] - xl[2]) * inv2a, (xl[1] - xl[3]) * inv2a,
                   (xl[2] - xl[0]) * inv2a};

  // 2. local velocities and angular velocities
  T vl[3][4], tl[2][4];  // v^x, v^y, v^z; w^x, w^y
  for (int i = 0; i < 4; ++i) {
    const Vec3<T> v{nd.vx[i], nd.vy[i], nd.vz[i]};
    const Vec3<T> w{nd.wx[i], nd.wy[i], nd.wz[i]};
    vl[0][i] = dot(fr.e1, v);
    vl[1][i] = dot(fr.e2, v);
    vl[2][i] = dot(fr.e3, v);
    tl[0][i] = dot(fr.e1, w);
    tl[1][i] = dot(fr.e2, w);
  }

  // 3. membrane and curvature rates, in-plane spin
  T dxx(0), dyy(0), gxy(0), kxx(0), kyy(0), kxy(0), dvyx(0), dvxy(0);
  for (int i = 0; i < 4; ++i) {
    dxx = fma(b1[i], vl[0][i], dxx);
    dyy = fma(b2[i], vl[1][i], dyy);
    dvxy = fma(b2[i], vl[0][i], dvxy);
    dvyx = fma(b1[i], vl[1][i], dvyx);
    kxx = fma(b1[i], tl[1][i], kxx);
    kyy = fma(-b2[i], tl[0][i], kyy);
    kxy = fma(b2[i], tl[1][i], fma(-b1[i], tl[0][i], kxy));
  }
  gxy = dvxy + dvyx;
  const T spin = T(0.5) * (dvyx - dvxy);

  // 4. transverse shear from the edge (covariant) shear strains, at the centre
  const T gax = T(0.5) * (xl[1] - xl[0]), gay = T(0.5) * (yl[1] - yl[0]);
  const T gbx = T(0.5) * (xl[2] - xl[1]), gby = T(0.5) * (yl[2] - yl[1]);
  const T gcx = T(0.5) * (xl[2] - xl[3]), gcy = T(0.5) * (yl[2] - yl[3]);
  const T gdx = T(0.5) * (xl[3] - xl[0]), gdy = T(0.5) * (yl[3] - yl[0]);
  const T gxix = T(0.5) * (gax + gcx), gxiy = T(0.5) * (gay + gcy);
  const T getx = T(0.5) * (gbx + gdx), gety = T(0.5) * (gby + gdy);
  const T det = gxix * gety - gxiy * getx;  // = A / 4
  const T inv_det = T(1) / select(det > T(0), det, T(1));
  T psx[4], psy[4];  // psi = (w^y, -w^x)
  for (int i = 0; i < 4; ++i) {
    psx[i] = tl[1][i];
    psy[i] = -tl[0][i];
  }
  auto edge = [&](int i, int j, const T& gx, const T& gy) {
    return T(0.5) * (vl[2][j] - vl[2][i]) +
           T(0.5) * ((psx[i] + psx[j]) * gx + (psy[i] + psy[j]) * gy);
  };
  const T gam_xi = T(0.5) * (edge(0, 1, gax, gay) + edge(3, 2, gcx, gcy));
  const T gam_eta = T(0.5) * (edge(1, 2, gbx, gby) + edge(0, 3, gdx, gdy));
  const T gam_x = (gety * gam_xi - gxiy * gam_eta) * inv_det;  // 2 d_zx
  const T gam_y = (gxix * gam_eta - getx * gam_xi) * inv_det;  // 2 d_yz

  // 5. in-plane rotation of the stored stress: material spin (Hughes-Winget) minus the frame's
  // rotation since t_{n-1} (side 0->1 then, in today's frame: (x^_1 - dt dv^x, -dt dv^y))
  T rc, rs;
  {
    const T a = T(0.5) * spin * dt;
    const T inv = T(1) / (T(1) + a * a);
    const T c1 = (T(1) - a * a) * inv, s1 = T(2) * a * inv;
    const T px = xl[1] - dt * (vl[0][1] - vl[0][0]);
    const T py = -dt * (vl[1][1] - vl[1][0]);
    const T rho = sqrt(px * px + py * py);
    const T inv_rho = T(1) / select(rho > T(0), rho, T(1));
    const T c2 = select(rho > T(0), px * inv_rho, T(1)), s2 = py * inv_rho;
    rc = c1 * c2 - s1 * s2;
    rs = s1 * c2 + c1 * s2;
  }
  auto turn = [&](T& ux, T& uy) {  // an in-plane vector
    const T tx = rc * ux - rs * uy;
    uy = rs * ux + rc * uy;
    ux = tx;
  };

  constexpr bool kErodes = MaterialState<Mat, T>::kErodes;
  const T alive = kErodes ? s[ctl.layout.alive] : T(1);

  // 6. transverse shear stress
  const double kg = ctl.shear_factor * ctl.mod.shear;
  turn(s[0], s[1]);
  const T tau_old_x = s[0], tau_old_y = s[1];
  s[0] = alive * (s[0] + dt * (T(kg) * gam_x));
  s[1] = alive * (s[1] + dt * (T(kg) * gam_y));

  // 7. through the thickness: rotate, update, integrate resultants (before and after)
  T n_old[3] = {T(0), T(0), T(0)}, n_new[3] = {T(0), T(0), T(0)};
  T m_old[3] = {T(0), T(0), T(0)}, m_new[3] = {T(0), T(0), T(0)};
  T failed(0);
  const T c2r = rc * rc, s2r = rs * rs, csr = rc * rs;
  for (int k = 0; k < ctl.nip; ++k) {
    double zeta, wk;
    shell_gauss_point(ctl.nip, k, zeta, wk);
    const double zk = 0.5 * th * zeta, wh = 0.5 * th * wk;
    T* sk = s + 2 + 3 * k;
    const T sxx = sk[0], syy = sk[1], sxy = sk[2];
    const T two_cs_xy = T(2) * csr * sxy;
    sk[0] = c2r * sxx - two_cs_xy + s2r * syy;
    sk[1] = s2r * sxx + two_cs_xy + c2r * syy;
    sk[2] = csr * (sxx - syy) + (c2r - s2r) * sxy;
    for (int c = 0; c < 3; ++c) {
      n_old[c] = fma(T(wh), sk[c], n_old[c]);
      m_old[c] = fma(T(wh * zk), sk[c], m_old[c]);
    }
    const T z(zk);
    failed = failed + shell_point_update(mat, ctl, k, s, fma(z, kxx, dxx), fma(z, kyy, dyy),
                                         T(0.5) * fma(z, kxy, gxy), dt);
    for (int c = 0; c < 3; ++c) {
      n_new[c] = fma(T(wh), sk[c], n_new[c]);
      m_new[c] = fma(T(wh * zk), sk[c], m_new[c]);
    }
  }
  T live = alive;
  if constexpr (kErodes) {  // erosion once enough points have failed
    live = alive * select(failed >= T(ctl.fail_points - 0.5), T(0), T(1));
    s[ctl.layout.alive] = live;
  }
  const T qx = T(th) * s[0], qy = T(th) * s[1];

  // 8. hourglass control
  const T hx = xl[0] - xl[1] + xl[2] - xl[3], hy = yl[0] - yl[1] + yl[2] - yl[3];
  const double hsign[4] = {1.0, -1.0, 1.0, -1.0};
  T gam[4];
  T bb(0);
  for (int i = 0; i < 4; ++i) {
    gam[i] = T(hsign[i]) - hx * b1[i] - hy * b2[i];
    bb = fma(b1[i], b1[i], fma(b2[i], b2[i], bb));
  }
  const T xc = T(0.25) * (xl[0] + xl[1] + xl[2] + xl[3]);
  const T yc = T(0.25) * (yl[0] + yl[1] + yl[2] + yl[3]);
  T qh[5] = {T(0), T(0), T(0), T(0), T(0)};  // rates: m x, m y, w, b x, b y
  for (int i = 0; i < 4; ++i) {
    qh[0] = fma(gam[i], vl[0][i], qh[0]);
    qh[1] = fma(gam[i], vl[1][i], qh[1]);
    const T rpsi = (xl[i] - xc) * psx[i] + (yl[i] - yc) * psy[i];
    qh[2] = fma(gam[i], vl[2][i] + T(0.5) * rpsi, qh[2]);
    qh[3] = fma(gam[i], tl[0][i], qh[3]);
    qh[4] = fma(gam[i], tl[1][i], qh[4]);
  }
  const HourglassParams& hg = ctl.hourglass;
  const double young = ctl.mod.young;
  const T cm = T(0.25 * hg.kappa_visc * ctl.mod.density * ctl.mod.c * th) * sqrt(area_s);
  const T alpha = max(T(th * th / 12.0), T(0.25) * area_s);  // as the rotary inertia
  const T cvis[5] = {cm, cm, cm, cm * alpha, cm * alpha};
  T qgen[5];
  T p_hg(0);
  if (ctl.layout.hg >= 0) {  // stiffness form: accumulated in the element frame
    T* qs = s + ctl.layout.hg;
    turn(qs[0], qs[1]);
    turn(qs[3], qs[4]);
    const T km = T(hg.kappa_stiff * young * th / 8.0) * area_s * bb;
    const T kw = T(hg.kappa_stiff * kg * th * th * th / 12.0) * bb;
    const T kb = T(hg.kappa_stiff * young * th * th * th / 192.0) * area_s * bb;
    const T ks[5] = {km, km, kw, kb, kb};
    for (int a = 0; a < 5; ++a) {
      const T old = qs[a];
      qs[a] = live * (old + dt * ks[a] * qh[a]);
      qgen[a] = cvis[a] * qh[a] + qs[a];
      p_hg = p_hg + (cvis[a] * qh[a] + T(0.5) * (old + qs[a])) * qh[a];
    }
  } else {
    for (int a = 0; a < 5; ++a) {
      qgen[a] = cvis[a] * qh[a];
      p_hg = p_hg + qgen[a] * qh[a];
    }
  }
  for (int a = 0; a < 5; ++a) qgen[a] = live * qgen[a];
  p_hg = live * p_hg;

  // 9. energies (the mean of the stresses before and after the update)
  {
    const T h(0.5);
    const T pm =
        (n_old[0] + n_new[0]) * dxx + (n_old[1] + n_new[1]) * dyy + (n_old[2] + n_new[2]) * gxy;
    const T pb =
        (m_old[0] + m_new[0]) * kxx + (m_old[1] + m_new[1]) * kyy + (m_old[2] + m_new[2]) * kxy;
    const T ps = T(th) * ((tau_old_x + s[0]) * gam_x + (tau_old_y + s[1]) * gam_y);
    e_int = e_int + dt * area * h * (pm + pb + ps);
    e_hg = e_hg + dt * p_hg;
  }

  // 10. nodal forces and moments in the element frame, then global
  const T qxi = (gety * qx - getx * qy) * inv_det, qeta = (gxix * qy - gxiy * qx) * inv_det;
  const T qa = T(0.25) * area * live;
  const T fw[4] = {-(qxi + qeta), qxi - qeta, qxi + qeta, qeta - qxi};  // x qa: internal
  const T fpx[4] = {qxi * gax + qeta * gdx, qxi * gax + qeta * gbx, qxi * gcx + qeta * gbx,
                    qxi * gcx + qeta * gdx};
  const T fpy[4] = {qxi * gay + qeta * gdy, qxi * gay + qeta * gby, qxi * gcy + qeta * gby,
                    qxi * gcy + qeta * gdy};
  const T al = area * live;
  for (int i = 0; i < 4; ++i) {
    const T fxl = -al * (b1[i] * n_new[0] + b2[i] * n_new[2]) - gam[i] * qgen[0];
    const T fyl = -al * (b2[i] * n_new[1] + b1[i] * n_new[2]) - gam[i] * qgen[1];
    const T fzl = -qa * fw[i] - gam[i] * qgen[2];
    const T rx = xl[i] - xc, ry = yl[i] - yc;
    const T half_gq = T(0.5) * gam[i] * qgen[2];
    const T mxl =
        al * (b2[i] * m_new[1] + b1[i] * m_new[2]) + qa * fpy[i] - gam[i] * qgen[3] + half_gq * ry;
    const T myl =
        -al * (b1[i] * m_new[0] + b2[i] * m_new[2]) - qa * fpx[i] - gam[i] * qgen[4] - half_gq * rx;
    out.fx[i] = fxl * fr.e1.x + fyl * fr.e2.x + fzl * fr.e3.x;
    out.fy[i] = fxl * fr.e1.y + fyl * fr.e2.y + fzl * fr.e3.y;
    out.fz[i] = fxl * fr.e1.z + fyl * fr.e2.z + fzl * fr.e3.z;
    out.mx[i] = mxl * fr.e1.x + myl * fr.e2.x;
    out.my[i] = mxl * fr.e1.y + myl * fr.e2.y;
    out.mz[i] = mxl * fr.e1.z + myl * fr.e2.z;
  }

  // 11. time step: A / longest side over the plate wave speed, breathing-mode factor
  T lmax(0);
  for (int i = 0; i < 4; ++i) {
    const int j = (i + 1) & 3;
    const Vec3<T> e{nd.x[j] - nd.x[i], nd.y[j] - nd.y[i], nd.z[j] - nd.z[i]};
    lmax = max(lmax, dot(e, e));
  }
  const T ls = area / sqrt(select(lmax > T(0), lmax, T(1)));
  out.dt = T(ctl.dt_factor / ctl.mod.c) * ls;
  out.area = area;
  if constexpr (kErodes) {
    out.dt = select(live > T(0), out.dt, T(1e30));
    out.area = select(live > T(0), out.area, T(1));  // why: a dead element may degenerate freely
  }
}

}  // namespace blunt
