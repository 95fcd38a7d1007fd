#include "scenes/shapes.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <stdexcept>

namespace blunt {

DiscMesh disc_mesh(double radius, int nc, int nr) {
  if (radius <= 0.0 || nc < 1 || nr < 1) throw std::invalid_argument("disc_mesh: bad arguments");
  DiscMesh d;
  const double a = 0.45 * radius;  // core half-side
  const int n = nc + 1;
  // core (nc + 1)^2 nodes, u fastest
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) d.nodes.push_back({-a + 2.0 * a * i / nc, -a + 2.0 * a * j / nc});
  auto core = [&](int i, int j) { return static_cast<std::int32_t>(i + n * j); };
  for (int j = 0; j < nc; ++j)
    for (int i = 0; i < nc; ++i)
      d.quads.push_back({core(i, j), core(i + 1, j), core(i + 1, j + 1), core(i, j + 1)});
  // the core boundary counter-clockwise, starting at the corner (a, -a)
  std::vector<std::int32_t> ring0;
  for (int k = 0; k < nc; ++k) ring0.push_back(core(nc, k));       // right edge, up
  for (int k = nc; k > 0; --k) ring0.push_back(core(k, nc));       // top edge, left
  for (int k = nc; k > 0; --k) ring0.push_back(core(0, k));        // left edge, down
  for (int k = 0; k < nc; ++k) ring0.push_back(core(k, 0));        // bottom edge, right
  const int np = 4 * nc;
  std::vector<std::int32_t> prev = ring0;
  for (int r = 1; r <= nr; ++r) {
    const double t = static_cast<double>(r) / nr;
    std::vector<std::int32_t> cur;
    for (int p = 0; p < np; ++p) {
      const double th = -0.25 * std::numbers::pi + 2.0 * std::numbers::pi * p / np;
      const auto& in = d.nodes[static_cast<std::size_t>(ring0[static_cast<std::size_t>(p)])];
      const double ox = radius * std::cos(th), oy = radius * std::sin(th);
      cur.push_back(static_cast<std::int32_t>(d.nodes.size()));
      d.nodes.push_back({in[0] + t * (ox - in[0]), in[1] + t * (oy - in[1])});
    }
    for (int p = 0; p < np; ++p) {
      const auto q = static_cast<std::size_t>((p + 1) % np), pp = static_cast<std::size_t>(p);
      d.quads.push_back({prev[pp], cur[pp], cur[q], prev[q]});
    }
    prev = cur;
  }
  d.boundary = prev;
  return d;
}

std::vector<std::int32_t> add_swept_disc(ModelBuilder& b, int part, const DiscMesh& disc,
                                         const std::vector<SweepFrame>& frames) {
  if (frames.size() < 2) throw std::invalid_argument("add_swept_disc: needs two frames or more");
  std::vector<std::int32_t> ids;
  const std::size_t nn = disc.nodes.size();
  for (const SweepFrame& f : frames)
    for (const auto& p : disc.nodes)
      ids.push_back(b.add_node(f.centre[0] + p[0] * f.u[0] + p[1] * f.v[0],
                               f.centre[1] + p[0] * f.u[1] + p[1] * f.v[1],
                               f.centre[2] + p[0] * f.u[2] + p[1] * f.v[2]));
  for (std::size_t k = 0; k + 1 < frames.size(); ++k)
    for (const auto& q : disc.quads) {
      auto at = [&](std::size_t layer, int c) {
        return ids[layer * nn + static_cast<std::size_t>(q[static_cast<std::size_t>(c)])];
      };
      b.add_hex(part, {at(k, 0), at(k, 1), at(k, 2), at(k, 3), at(k + 1, 0), at(k + 1, 1),
                       at(k + 1, 2), at(k + 1, 3)});
    }
  return ids;
}

std::vector<std::int32_t> add_cylinder(ModelBuilder& b, int part, const DiscMesh& disc,
                                       double z0, double length, int nz) {
  std::vector<SweepFrame> frames;
  for (int k = 0; k <= nz; ++k)
    frames.push_back({{0.0, 0.0, z0 + length * k / nz}, {1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}});
  return add_swept_disc(b, part, disc, frames);
}

std::vector<std::int32_t> add_ball(ModelBuilder& b, int part, const std::array<double, 3>& centre,
                                   double r, int n) {
  if (n < 2 || !(r > 0.0)) throw std::invalid_argument("add_ball: bad arguments");
  std::vector<std::int32_t> ids;
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        const double p[3] = {-1.0 + 2.0 * i / n, -1.0 + 2.0 * j / n, -1.0 + 2.0 * k / n};
        const double inf = std::max({std::abs(p[0]), std::abs(p[1]), std::abs(p[2])});
        const double two = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        const double s = two > 0.0 ? r * inf / two : 0.0;
        ids.push_back(b.add_node(centre[0] + s * p[0], centre[1] + s * p[1], centre[2] + s * p[2]));
      }
  const int m = n + 1;
  auto id = [&](int i, int j, int k) { return ids[static_cast<std::size_t>(i + m * (j + m * k))]; };
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        b.add_hex(part, {id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k),
                         id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1),
                         id(i, j + 1, k + 1)});
  return ids;
}

std::vector<std::int32_t> add_plate(ModelBuilder& b, int part, const std::array<double, 3>& origin,
                                    const std::array<double, 3>& edge1,
                                    const std::array<double, 3>& edge2, int nu, int nv) {
  if (nu < 1 || nv < 1) throw std::invalid_argument("add_plate: bad divisions");
  std::vector<std::int32_t> ids;
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) {
      const double s = static_cast<double>(i) / nu, t = static_cast<double>(j) / nv;
      ids.push_back(b.add_node(origin[0] + s * edge1[0] + t * edge2[0],
                               origin[1] + s * edge1[1] + t * edge2[1],
                               origin[2] + s * edge1[2] + t * edge2[2]));
    }
  auto id = [&](int i, int j) { return ids[static_cast<std::size_t>(i + (nu + 1) * j)]; };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i)
      b.add_shell(part, {id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
  return ids;
}

std::size_t add_skin(ModelBuilder& b, int part, int solid) {
  const auto& hexes = b.part_hexes(solid);
  auto face = [&](std::size_t e, int f) {
    std::array<std::int32_t, 4> q{};
    for (std::size_t j = 0; j < 4; ++j) q[j] = hexes[e][static_cast<std::size_t>(kHexFaces[f][j])];
    return q;
  };
  std::map<std::array<std::int32_t, 4>, int> count;
  for (std::size_t e = 0; e < hexes.size(); ++e)
    for (int f = 0; f < 6; ++f) {
      auto key = face(e, f);
      std::sort(key.begin(), key.end());
      ++count[key];
    }
  std::size_t added = 0;
  for (std::size_t e = 0; e < hexes.size(); ++e)
    for (int f = 0; f < 6; ++f) {
      auto key = face(e, f);
      std::sort(key.begin(), key.end());
      if (count[key] != 1) continue;
      const auto q = face(e, f);  // counter-clockwise seen from outside: the normal points out
      b.add_shell(part, q);
      ++added;
    }
  return added;
}

}  // namespace blunt
