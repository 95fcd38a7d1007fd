#include "scenes/specimen.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <type_traits>

#include "engine/error.hpp"
#include "engine/executor.hpp"
#include "engine/solver.hpp"
#include "scenes/shapes.hpp"

namespace blunt {

namespace {

template <class... F>
struct overloaded : F... {
  using F::operator()...;
};
template <class... F>
overloaded(F...) -> overloaded<F...>;

void scale_density(MaterialParams& m, double s) {
  std::visit(overloaded{[&](ViscoOgdenParams& p) {
                          p.density *= s;
                          p.ogden.density *= s;
                        },
                        [&](auto& p) { p.density *= s; }},
             m);
}

double density_of(const MaterialParams& m) {
  return std::visit([](const auto& p) { return p.density; }, m);
}

// A velocity boundary condition on `nodes`: the given dofs held, at vz along z (0 along x, y),
// ramped over `ramp` (s).
void add_axial_bc(Model& m, const std::string& name, std::vector<std::int32_t> nodes,
                  std::uint8_t dofs, double vz, double ramp) {
  VelocityBC c;
  c.name = name;
  c.nodes = std::move(nodes);
  c.dofs = dofs;
  c.vx.assign(c.nodes.size(), 0.0);
  c.vy.assign(c.nodes.size(), 0.0);
  c.vz.assign(c.nodes.size(), vz);
  c.ramp_time = ramp;
  m.velocity_bcs.push_back(std::move(c));
}

// Area of a disc mesh (a polygon, slightly below pi R^2), m^2.
double disc_area(const DiscMesh& disc) {
  double a = 0.0;
  for (const auto& q : disc.quads) {
    const auto& p0 = disc.nodes[static_cast<std::size_t>(q[0])];
    const auto& p1 = disc.nodes[static_cast<std::size_t>(q[1])];
    const auto& p2 = disc.nodes[static_cast<std::size_t>(q[2])];
    const auto& p3 = disc.nodes[static_cast<std::size_t>(q[3])];
    a += 0.5 * ((p2[0] - p0[0]) * (p3[1] - p1[1]) - (p3[0] - p1[0]) * (p2[1] - p0[1]));
  }
  return a;
}

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Incompressible Ogden Cauchy stress in uniaxial stress at stretch lambda, Pa.
double ogden_uniaxial(const OgdenParams& p, double lambda) {
  double s = 0.0;
  for (int k = 0; k < p.terms; ++k)
    s += p.mu[k] * (std::pow(lambda, p.alpha[k]) - std::pow(lambda, -0.5 * p.alpha[k]));
  return s;
}

}  // namespace

void small_strain_moduli(const MaterialParams& m, double& young, double& poisson) {
  auto from_kg = [&](double k, double g) {
    young = 9.0 * k * g / (3.0 * k + g);
    poisson = (3.0 * k - 2.0 * g) / (2.0 * (3.0 * k + g));
  };
  std::visit(overloaded{[&](const ElasticParams& p) { from_kg(p.lambda + 2.0 / 3.0 * p.mu, p.mu); },
                        [&](const JohnsonCookParams& p) { from_kg(p.bulk, p.shear); },
                        [&](const OgdenParams& p) { from_kg(p.bulk, p.shear_modulus()); },
                        [&](const ViscoOgdenParams& p) {
                          from_kg(p.ogden.bulk, p.ogden.shear_modulus());
                        }},
             m);
}

std::string uniaxial_closed_form(const MaterialParams& mat, std::vector<SpecimenPoint>& pts) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  double young, poisson;
  small_strain_moduli(mat, young, poisson);
  return std::visit(
      overloaded{
          [&](const ElasticParams&) {
            for (auto& p : pts) p.closed_form = young * p.true_strain;
            return std::string("hypoelastic (Jaumann) uniaxial stress: E ln(L/L0)");
          },
          [&](const JohnsonCookParams& jc) {
            bool failed = false;
            for (std::size_t i = 0; i < pts.size(); ++i) {
              const double e = std::abs(pts[i].true_strain);
              // the true strain rate from the neighbouring samples
              const std::size_t a = i > 0 ? i - 1 : i, b = i + 1 < pts.size() ? i + 1 : i;
              const double rate = b > a ? std::abs(pts[b].true_strain - pts[a].true_strain) /
                                              (pts[b].time - pts[a].time)
                                        : 0.0;
              const double rf = 1.0 + jc.c * std::log(std::max(rate / jc.rate0, 1.0));
              double ep = 0.0;
              if (young * e > jc.a * rf) {
                // E (e - ep) = (A + B ep^n) rf, by bisection on [0, e] (monotone)
                double lo = 0.0, hi = e;
                for (int it = 0; it < 200; ++it) {
                  const double mid = 0.5 * (lo + hi);
                  const double f = young * (e - mid) - (jc.a + jc.b * std::pow(mid, jc.n)) * rf;
                  (f > 0.0 ? lo : hi) = mid;
                }
                ep = 0.5 * (lo + hi);
              }
              failed = failed || ep >= jc.eps_fail;
              const double s = young * (e - ep);
              pts[i].closed_form = failed ? nan : std::copysign(s, pts[i].true_strain);
            }
            return std::string(
                "Johnson-Cook uniaxial stress: E (eps - eps_p) = sig_y(eps_p, rate), up to the "
                "failure strain");
          },
          [&](const OgdenParams& og) {
            for (auto& p : pts) p.closed_form = ogden_uniaxial(og, std::exp(p.true_strain));
            return std::string(
                "incompressible Ogden uniaxial stress: sum mu_k (lambda^a_k - lambda^(-a_k/2))");
          },
          [&](const ViscoOgdenParams& v) {
            // sigma = g_inf s_e + sum g_i h_i, h_i by the exact-exponential recursion with s_e
            // piecewise linear in time between samples (kernels/materials/prony.hpp)
            const PronyParams& pr = v.prony;
            double h[PronyParams::kMaxTerms] = {0, 0, 0, 0, 0, 0};
            double s_old = 0.0, t_old = 0.0;
            for (auto& p : pts) {
              const double s_e = ogden_uniaxial(v.ogden, std::exp(p.true_strain));
              const double dt = p.time - t_old;
              double s = pr.g_inf() * s_e;
              for (int i = 0; i < pr.terms; ++i) {
                const double x = dt / pr.tau[i];
                const double ramp = x > 1e-12 ? -std::expm1(-x) / x : 1.0;
                h[i] = std::exp(-x) * h[i] + ramp * (s_e - s_old);
                s += pr.g[i] * h[i];
              }
              p.closed_form = s;
              s_old = s_e;
              t_old = p.time;
            }
            return std::string(
                "incompressible Ogden uniaxial stress through the Prony hereditary integral");
          }},
      mat);
}

SpecimenResult run_uniaxial(const MaterialParams& mat_in, const UniaxialTest& test) {
  UniaxialTest t = test;
  if (t.length <= 0.0) t.length = (t.tension ? 2.0 : 1.0) * t.diameter;
  if (t.core_cells % 2 != 0) throw InputError("uniaxial specimen: core_cells must be even");
  if (!(t.rate > 0.0) || !(t.strain > 0.0) || !(t.strain < (t.tension ? 5.0 : 0.9)))
    throw InputError("uniaxial specimen: the rate must be positive and the strain in (0, " +
                     std::string(t.tension ? "5" : "0.9") + ")");
  SpecimenResult res;
  double young, poisson;
  small_strain_moduli(mat_in, young, poisson);
  const double rho = density_of(mat_in);
  const double t_load = t.strain / t.rate;
  const double t_wave = t.length / std::sqrt(young / rho);
  const double ratio = t_load / t_wave;
  res.mass_scale = std::max(1.0, (ratio / t.quasi_static_ratio) * (ratio / t.quasi_static_ratio));
  MaterialParams mat = mat_in;
  scale_density(mat, res.mass_scale);

  ModelBuilder b;
  HexControl ctl;
  ctl.hourglass = t.hourglass ? *t.hourglass : default_hourglass(mat);
  const int part = b.add_part("specimen", "specimen", mat, ctl);
  const DiscMesh disc = disc_mesh(0.5 * t.diameter, t.core_cells, t.ring_cells);
  const std::vector<std::int32_t> ids = add_cylinder(b, part, disc, 0.0, t.length, t.layers);
  Model m = b.build();
  const std::size_t nd = disc.nodes.size();
  const std::vector<std::int32_t> bottom(ids.begin(), ids.begin() + static_cast<long>(nd));
  const std::vector<std::int32_t> top(ids.end() - static_cast<long>(nd), ids.end());
  const auto centre = static_cast<std::size_t>(t.core_cells / 2 * (t.core_cells + 2));
  const std::size_t east = static_cast<std::size_t>(
      disc.boundary[static_cast<std::size_t>(t.core_cells / 2)]);  // the node at angle 0
  const double v = (t.tension ? 1.0 : -1.0) * t.rate * t.length;
  const double t_ramp = 0.02 * t_load;
  add_axial_bc(m, "bottom", bottom, kDofZ, 0.0, 0.0);
  add_axial_bc(m, "top", top, kDofZ, v, t_ramp);
  add_axial_bc(m, "centre", {bottom[centre], top[centre]}, kDofX | kDofY, 0.0, 0.0);
  add_axial_bc(m, "east", {bottom[east]}, kDofY, 0.0, 0.0);  // why: no spin about the axis
  apply_velocity_bcs(m);
  res.elements = m.num_elements();

  Executor exec(t.threads);
  SolverOptions opt;
  opt.t_end = t_load + 0.5 * t_ramp;  // why: the ramp lags the target strain by t_ramp / 2
  Solver s(m, exec, opt);
  const double a0 = disc_area(disc);
  const double interval = opt.t_end / t.samples;
  double next = 0.0;
  const double w0 = now_seconds();
  try {
    for (;;) {
      s.step();
      const bool last = s.finished();
      const bool fresh = res.points.empty() || s.time() > res.points.back().time;
      if (fresh && (last || s.time() >= next - 1e-9 * interval)) {
        while (next <= s.time() + 1e-9 * interval) next += interval;
        const EnergyBalance e = s.energy();
        if (static_cast<std::size_t>(e.num_eroded) == res.elements) {
          res.broken = true;  // every element eroded: the specimen has broken, nothing to load
          break;
        }
        double f = 0.0;
        for (std::int32_t i : top) f += m.nodes.rz[static_cast<std::size_t>(i)];
        double pos[3], vel[3];
        s.node_state(static_cast<std::size_t>(top[centre]), pos, vel);
        double vol = 0.0;
        for (const HexGroup& g : m.groups)
          for (std::size_t k = 0; k < g.num_elem; ++k) vol += g.vol[k];
        const double len = pos[2];
        SpecimenPoint p;
        p.time = s.time();
        p.eng_strain = len / t.length - 1.0;
        p.eng_stress = f / a0;
        p.true_strain = std::log(len / t.length);
        p.true_stress = f * len / vol;
        p.closed_form = std::numeric_limits<double>::quiet_NaN();
        res.points.push_back(p);
        if (s.time() > 0.5 * t_load && e.internal > 0.0)
          res.max_kinetic_ratio = std::max(res.max_kinetic_ratio, e.kinetic / e.internal);
      }
      if (last) break;
    }
    res.cycles = s.cycle() + 1;
  } catch (const SolverFailure& e) {
    res.failed = true;
    res.failure = e.what();
    res.cycles = s.cycle();
  }
  res.wall_seconds = now_seconds() - w0;
  res.closed_form = uniaxial_closed_form(mat_in, res.points);
  return res;
}

BendingResult run_three_point_bending(const MaterialParams& mat, const BendingTest& test) {
  BendingTest t = test;
  if (t.layers == 0) t.layers = 2 * static_cast<int>(std::lround(2.0 * t.span / t.diameter));
  if (t.layers % 2 != 0 || t.layers < 4)
    throw InputError("three-point bending: layers must be even and at least 4");
  if (t.core_cells < 2 || t.core_cells % 2 != 0 || t.ring_cells < 1)  // why: a node on the axis
    throw InputError("three-point bending: core_cells must be even, ring_cells at least 1");
  const bool shell = t.cortical.has_value();
  const double th = t.cortical_thickness;
  if (shell && !(th > 0.0 && th < t.diameter))
    throw InputError("three-point bending: the cortical thickness must be in (0, diameter)");
  BendingResult res;
  small_strain_moduli(mat, res.young, res.poisson);
  const double r = 0.5 * t.diameter, l = t.span, dia = t.diameter;
  const double area = std::numbers::pi * r * r;
  const double inertia = std::numbers::pi * std::pow(dia, 4) / 64.0;
  const double kappa = 6.0 * (1.0 + res.poisson) / (7.0 + 6.0 * res.poisson);  // circle
  // E I, kappa G A and the mass per length of the section as modelled (specimen.hpp)
  double rigidity = res.young * inertia;
  double shear_rigidity = kappa * res.young / (2.0 * (1.0 + res.poisson)) * area;
  double line_mass = density_of(mat) * area;
  if (shell) {
    double e_cor, nu_cor;
    small_strain_moduli(*t.cortical, e_cor, nu_cor);
    const double i_shell =
        std::numbers::pi / 64.0 * (std::pow(dia + th, 4) - std::pow(dia - th, 4));
    const double a_shell = std::numbers::pi * dia * th;  // the annulus d - t .. d + t
    const double kappa_tube = 2.0 * (1.0 + nu_cor) / (4.0 + 3.0 * nu_cor);  // thin tube (Cowper)
    rigidity += e_cor * i_shell;
    shear_rigidity += kappa_tube * e_cor / (2.0 * (1.0 + nu_cor)) * a_shell;
    line_mass += density_of(*t.cortical) * a_shell;
  }
  res.rigidity = rigidity;
  res.euler_bernoulli = 48.0 * rigidity / (l * l * l);
  res.timoshenko = 1.0 / (1.0 / res.euler_bernoulli + l / (4.0 * shear_rigidity));
  const double omega1 = std::pow(std::numbers::pi / l, 2) * std::sqrt(rigidity / line_mass);
  const double t_load = t.periods * 2.0 * std::numbers::pi / omega1;
  const double delta = t.deflection > 0.0 ? t.deflection : l / 400.0;
  const double t_ramp = 0.5 * t_load;
  const double v = delta / (t_load - 0.5 * t_ramp);

  ModelBuilder b;
  HexControl ctl;
  ctl.hourglass = t.hourglass;
  const int part = b.add_part("beam", "beam", mat, ctl);
  const DiscMesh disc = disc_mesh(r, t.core_cells, t.ring_cells);
  std::vector<SweepFrame> frames;
  for (int k = 0; k <= t.layers; ++k)
    frames.push_back({{-0.5 * l + l * k / t.layers, 0.0, 0.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, 1.0}});
  const std::vector<std::int32_t> ids = add_swept_disc(b, part, disc, frames);
  const std::size_t nd = disc.nodes.size();
  if (shell) {
    ShellControl sc;
    sc.thickness = th;
    sc.hourglass = t.cortical_hourglass;
    const int cortex = b.add_shell_part("cortex", "cortex", *t.cortical, sc);
    // the outer faces of the ring: boundary nodes j, j + 1 (counter-clockwise in (u, v)) of
    // sections k, k + 1; with the sweep along u x v = x the normal of this order is outward
    const std::size_t nb = disc.boundary.size();
    for (int k = 0; k < t.layers; ++k)
      for (std::size_t j = 0; j < nb; ++j) {
        auto at = [&](int layer, std::size_t jj) {
          return ids[nd * static_cast<std::size_t>(layer) +
                     static_cast<std::size_t>(disc.boundary[jj % nb])];
        };
        b.add_shell(cortex, {at(k, j), at(k, j + 1), at(k + 1, j + 1), at(k + 1, j)});
      }
  }
  Model m = b.build();
  auto section = [&](int k) {
    return std::vector<std::int32_t>(ids.begin() + static_cast<long>(nd * k),
                                     ids.begin() + static_cast<long>(nd * (k + 1)));
  };
  std::vector<std::int32_t> ends = section(0), mid = section(t.layers / 2), mid_axis;
  const std::vector<std::int32_t> last = section(t.layers);
  ends.insert(ends.end(), last.begin(), last.end());
  for (std::size_t i = 0; i < nd; ++i)
    if (std::abs(disc.nodes[i][0]) < 1e-9 * r) mid_axis.push_back(mid[i]);
  add_axial_bc(m, "ends", ends, kDofZ, 0.0, 0.0);
  // why x: the mid-span section stays plane by symmetry; mid_axis: no lateral motion or twist
  add_axial_bc(m, "mid", mid, kDofX | kDofZ, -v, t_ramp);
  m.velocity_bcs.back().rot_dofs = kDofY | kDofZ;  // shell nodes: the mirror symmetry's
  add_axial_bc(m, "mid_axis", mid_axis, kDofY, 0.0, 0.0);
  apply_velocity_bcs(m);
  res.elements = m.num_elements();
  res.shells = m.num_shells();

  Executor exec(t.threads);
  SolverOptions opt;
  opt.t_end = t_load;
  Solver s(m, exec, opt);
  const double w0 = now_seconds();
  // least-squares slope of F(delta) over the second half of the loading
  double sx = 0, sy = 0, sxx = 0, sxy = 0, n = 0;
  for (;;) {
    s.step();
    if (s.time() > 0.5 * t_load) {
      double f = 0.0;
      for (std::int32_t i : mid) f -= m.nodes.rz[static_cast<std::size_t>(i)];
      double pos[3], vel[3];
      s.node_state(static_cast<std::size_t>(mid[0]), pos, vel);
      const double d = -(pos[2] - m.nodes.z0[static_cast<std::size_t>(mid[0])]);
      sx += d;
      sy += f;
      sxx += d * d;
      sxy += d * f;
      n += 1.0;
    }
    if (s.finished()) break;
  }
  res.cycles = s.cycle() + 1;
  res.wall_seconds = now_seconds() - w0;
  res.stiffness = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  return res;
}

}  // namespace blunt
