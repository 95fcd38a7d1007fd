#include "engine/shells.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace blunt {

bool is_shell_part(const Model& m, int part) {
  return part >= 0 && static_cast<std::size_t>(part) < m.registry.parts.size() &&
         !m.registry.parts[static_cast<std::size_t>(part)].shell_groups.empty();
}

ShellSurface shell_part_surface(const Model& m, int part) {
  if (!is_shell_part(m, part))
    throw std::invalid_argument("shell_part_surface: part " + std::to_string(part) +
                                " is not a shell part");
  const Part& p = m.registry.parts[static_cast<std::size_t>(part)];
  ShellSurface s;
  s.thickness = p.thickness;
  for (const int gi : p.shell_groups) {
    const ShellGroup& g = m.shells[static_cast<std::size_t>(gi)];
    for (std::size_t e = 0; e < g.num_elem; ++e) {
      s.quads.push_back({g.conn[0][e], g.conn[1][e], g.conn[2][e], g.conn[3][e]});
      s.elements.push_back({gi, static_cast<std::int32_t>(e)});
    }
  }
  return s;
}

ShellFrame<double> shell_frame_at(const ShellGroup& g, std::size_t e, const double* x,
                                  const double* y, const double* z) {
  double xe[4], ye[4], ze[4];
  for (std::size_t k = 0; k < 4; ++k) {
    const auto i = static_cast<std::size_t>(g.conn[k][e]);
    xe[k] = x[i];
    ye[k] = y[i];
    ze[k] = z[i];
  }
  ShellFrame<double> f;
  shell_frame(xe, ye, ze, f);
  return f;
}

Sym6<double> shell_stress_global(const ShellGroup& g, std::size_t e, int point,
                                 const ShellFrame<double>& f) {
  const ShellControl& c = g.control;
  double sl[3] = {0.0, 0.0, 0.0};  // in-plane xx, yy, xy in the element frame
  if (point >= 0) {
    for (int j = 0; j < 3; ++j) sl[j] = g.at(2 + 3 * point + j, e);
  } else {
    for (int k = 0; k < c.nip; ++k) {
      double zeta, w;
      shell_gauss_point(c.nip, k, zeta, w);
      for (int j = 0; j < 3; ++j) sl[j] += 0.5 * w * g.at(2 + 3 * k + j, e);
    }
  }
  const double tzx = g.at(0, e), tyz = g.at(1, e);
  const double loc[3][3] = {{sl[0], sl[2], tzx}, {sl[2], sl[1], tyz}, {tzx, tyz, 0.0}};
  const double b[3][3] = {
      {f.e1.x, f.e1.y, f.e1.z}, {f.e2.x, f.e2.y, f.e2.z}, {f.e3.x, f.e3.y, f.e3.z}};
  auto comp = [&](int i, int j) {
    double s = 0.0;
    for (int a = 0; a < 3; ++a)
      for (int bb = 0; bb < 3; ++bb) s += loc[a][bb] * b[a][i] * b[bb][j];
    return s;
  };
  return {comp(0, 0), comp(1, 1), comp(2, 2), comp(0, 1), comp(1, 2), comp(2, 0)};
}

double shell_max_plastic_strain(const ShellGroup& g, std::size_t e) {
  double eps = 0.0;
  for (int k = 0; g.control.layout.eps >= 0 && k < g.control.nip; ++k)
    eps = std::max(eps, g.at(g.control.layout.eps + k, e));
  return eps;
}

}  // namespace blunt
