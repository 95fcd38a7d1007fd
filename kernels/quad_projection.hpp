// kernels/quad_projection.hpp -- closest point of a point on a bilinear quadrilateral segment
// (node-to-segment contact, issue 4).
//
// Segment x(xi, eta) = sum_a N_a(xi, eta) x_a, N_a = 1/4 (1 + xi xi_a)(1 + eta eta_a), nodes
// counter-clockwise seen from outside (xi_a, eta_a) = (-1,-1), (1,-1), (1,1), (-1,1). The closest
// point minimises |x(xi, eta) - p|^2 over [-1, 1]^2: Gauss-Newton steps from the centre, each
// clamped to the square (at most 4, ending when the step is below 1e-12; for the flat or mildly
// warped faces of a hex mesh that is 2-3). The outward normal there is n = x_xi x x_eta /
// |x_xi x x_eta|, and the signed gap g = (p - x(xi, eta)) . n (negative: p is behind the segment).
//
// Written once for scalar and SIMD lanes (design.md Sec. 4): project_on_quad_lanes<T> takes one
// segment and point per lane; a lane that has converged (or met a degenerate Jacobian) keeps its
// iterate while the others go on, which is what the scalar loop's early exit does, so a lane
// gives the scalar result bit for bit. The segment is evaluated in monomial form,
// x = c0 + xi a + eta b + xi eta c (a third of the nodal form's operations per iteration).
#pragma once

#include "kernels/math.hpp"
#include "kernels/tensor.hpp"

namespace blunt {

template <class T>
struct QuadProjectionLanes {
  T xi, eta;
  T w[4];                // N_a at (xi, eta)
  Vec3<T> point;         // x(xi, eta)
  Vec3<T> normal;        // outward unit normal there ((0, 0, 1) on a degenerate segment)
  T gap;                 // (p - point) . normal, m
  T distance;            // |p - point|, m
};

struct QuadProjection {
  double xi = 0.0, eta = 0.0;
  double w[4] = {0.25, 0.25, 0.25, 0.25};  // N_a at (xi, eta)
  Vec3<double> point{0, 0, 0};             // x(xi, eta)
  Vec3<double> normal{0, 0, 1};            // outward unit normal there
  double gap = 0.0;                        // (p - point) . normal, m
  double distance = 0.0;                   // |p - point|, m
};

namespace quad_detail {
// s v + w, fused
template <class T>
BLUNT_HD inline Vec3<T> axpy(const T& s, const Vec3<T>& v, const Vec3<T>& w) {
  using blunt::math::fma;
  return {fma(s, v.x, w.x), fma(s, v.y, w.y), fma(s, v.z, w.z)};
}
}  // namespace quad_detail

template <class T>
BLUNT_HD inline QuadProjectionLanes<T> project_on_quad_lanes(const Vec3<T>* x, const Vec3<T>& p) {
  using namespace blunt::math;
  using quad_detail::axpy;
  const T q(0.25), one(1.0);
  const Vec3<T> s02 = x[0] + x[2], s13 = x[1] + x[3], d20 = x[2] - x[0], d31 = x[3] - x[1];
  const Vec3<T> c0 = q * (s02 + s13);  // x(0, 0)
  const Vec3<T> a = q * (d20 - d31);   // d x / d xi at eta = 0
  const Vec3<T> b = q * (d20 + d31);   // d x / d eta at xi = 0
  const Vec3<T> c = q * (s02 - s13);   // the warp: d2 x / d xi d eta
  T xi(0.0), eta(0.0);
  auto live = xi == xi;  // every lane iterates
  for (int it = 0; it < 4; ++it) {
    const Vec3<T> dxi = axpy(eta, c, a), deta = axpy(xi, c, b);
    const Vec3<T> r = p - axpy(eta, deta, axpy(xi, a, c0));
    // Gauss-Newton: [dxi.dxi dxi.deta; . deta.deta] (dxi, deta)^T = (r.dxi, r.deta)
    const T a11 = dot(dxi, dxi), a12 = dot(dxi, deta), a22 = dot(deta, deta);
    const T b1 = dot(r, dxi), b2 = dot(r, deta);
    const T det = a11 * a22 - a12 * a12;
    const auto ok = live && (det > T(0.0));
    const T inv = one / det;
    const T xi_n = min(max(xi + (a22 * b1 - a12 * b2) * inv, -one), one);
    const T eta_n = min(max(eta + (a11 * b2 - a12 * b1) * inv, -one), one);
    const T step = abs(xi_n - xi) + abs(eta_n - eta);
    xi = select(ok, xi_n, xi);
    eta = select(ok, eta_n, eta);
    live = ok && !(step < T(1e-12));  // converged (a flat parallelogram: after the first step)
    if (all(!live)) break;
  }
  QuadProjectionLanes<T> out;
  out.xi = xi;
  out.eta = eta;
  const T xm = one - xi, xp = one + xi, em = one - eta, ep = one + eta;
  out.w[0] = q * xm * em;
  out.w[1] = q * xp * em;
  out.w[2] = q * xp * ep;
  out.w[3] = q * xm * ep;
  const Vec3<T> dxi = axpy(eta, c, a), deta = axpy(xi, c, b);
  out.point = axpy(eta, deta, axpy(xi, a, c0));
  const Vec3<T> nn = cross(dxi, deta);
  const T len = sqrt(dot(nn, nn));
  const auto has = len > T(0.0);
  const T il = one / select(has, len, one);
  out.normal = {select(has, il * nn.x, T(0.0)), select(has, il * nn.y, T(0.0)),
                select(has, il * nn.z, one)};
  const Vec3<T> r = p - out.point;
  out.gap = dot(r, out.normal);
  out.distance = sqrt(dot(r, r));
  return out;
}

// One segment (nodes x[0..3]) and point p.
BLUNT_HD inline QuadProjection project_on_quad(const Vec3<double>* x, const Vec3<double>& p) {
  const QuadProjectionLanes<double> l = project_on_quad_lanes<double>(x, p);
  QuadProjection q;
  q.xi = l.xi;
  q.eta = l.eta;
  for (int k = 0; k < 4; ++k) q.w[k] = l.w[k];
  q.point = l.point;
  q.normal = l.normal;
  q.gap = l.gap;
  q.distance = l.distance;
  return q;
}

}  // namespace blunt
