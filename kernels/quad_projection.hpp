// kernels/quad_projection.hpp -- closest point of a point on a bilinear quadrilateral segment
// (node-to-segment contact, issue 4).
//
// Segment x(xi, eta) = sum_a N_a(xi, eta) x_a, N_a = 1/4 (1 + xi xi_a)(1 + eta eta_a), nodes
// counter-clockwise seen from outside (xi_a, eta_a) = (-1,-1), (1,-1), (1,1), (-1,1). The closest
// point minimises |x(xi, eta) - p|^2 over [-1, 1]^2: Gauss-Newton steps from the centre, each
// clamped to the square (at most 4, ending when the step is below 1e-12; for the flat or mildly
// warped faces of a hex mesh that is 2-3). The outward normal there is n = x_xi x x_eta / |x_xi x x_eta|, and the
// signed gap g = (p - x(xi, eta)) . n (negative: p is behind the segment).
#pragma once

#include "kernels/math.hpp"
#include "kernels/tensor.hpp"

namespace blunt {

struct QuadProjection {
  double xi = 0.0, eta = 0.0;
  double w[4] = {0.25, 0.25, 0.25, 0.25};  // N_a at (xi, eta)
  Vec3<double> point{0, 0, 0};             // x(xi, eta)
  Vec3<double> normal{0, 0, 1};            // outward unit normal there
  double gap = 0.0;                        // (p - point) . normal, m
  double distance = 0.0;                   // |p - point|, m
};

BLUNT_HD inline QuadProjection project_on_quad(const Vec3<double>* x, const Vec3<double>& p) {
  using namespace blunt::math;
  constexpr double sx[4] = {-1, 1, 1, -1}, sy[4] = {-1, -1, 1, 1};
  QuadProjection q;
  Vec3<double> dxi{0, 0, 0}, deta{0, 0, 0};
  for (int it = 0; it < 4; ++it) {
    q.point = Vec3<double>{0, 0, 0};
    dxi = Vec3<double>{0, 0, 0};
    deta = Vec3<double>{0, 0, 0};
    for (int a = 0; a < 4; ++a) {
      const double na = 0.25 * (1 + q.xi * sx[a]) * (1 + q.eta * sy[a]);
      q.point = q.point + na * x[a];
      dxi = dxi + (0.25 * sx[a] * (1 + q.eta * sy[a])) * x[a];
      deta = deta + (0.25 * sy[a] * (1 + q.xi * sx[a])) * x[a];
    }
    const Vec3<double> r = p - q.point;
    // Gauss-Newton: [dxi.dxi dxi.deta; . deta.deta] (dxi, deta)^T = (r.dxi, r.deta)
    const double a11 = dot(dxi, dxi), a12 = dot(dxi, deta), a22 = dot(deta, deta);
    const double b1 = dot(r, dxi), b2 = dot(r, deta);
    const double det = a11 * a22 - a12 * a12;
    if (!(det > 0.0)) break;
    const double xi = min(max(q.xi + (a22 * b1 - a12 * b2) / det, -1.0), 1.0);
    const double eta = min(max(q.eta + (a11 * b2 - a12 * b1) / det, -1.0), 1.0);
    const double step = abs(xi - q.xi) + abs(eta - q.eta);
    q.xi = xi;
    q.eta = eta;
    if (step < 1e-12) break;  // converged (a flat parallelogram: after the first step)
  }
  q.point = Vec3<double>{0, 0, 0};
  dxi = Vec3<double>{0, 0, 0};
  deta = Vec3<double>{0, 0, 0};
  for (int a = 0; a < 4; ++a) {
    q.w[a] = 0.25 * (1 + q.xi * sx[a]) * (1 + q.eta * sy[a]);
    q.point = q.point + q.w[a] * x[a];
    dxi = dxi + (0.25 * sx[a] * (1 + q.eta * sy[a])) * x[a];
    deta = deta + (0.25 * sy[a] * (1 + q.xi * sx[a])) * x[a];
  }
  const Vec3<double> nn = cross(dxi, deta);
  const double len = sqrt(dot(nn, nn));
  q.normal = len > 0.0 ? (1.0 / len) * nn : Vec3<double>{0, 0, 1};
  const Vec3<double> r = p - q.point;
  q.gap = dot(r, q.normal);
  q.distance = sqrt(dot(r, r));
  return q;
}

}  // namespace blunt
