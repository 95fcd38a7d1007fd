#include "engine/history.hpp"

#include <stdexcept>
#include <utility>

#include "engine/shells.hpp"

namespace blunt {

namespace {
const char* const kAxis[3] = {"x", "y", "z"};
const char* const kVoigt[6] = {"xx", "yy", "zz", "xy", "yz", "zx"};
}  // namespace

HistoryRecorder::HistoryRecorder() {
  columns_ = {{"time", "s"},       {"cycle", "-"},       {"dt", "s"},          {"E_kinetic", "J"},
              {"E_internal", "J"}, {"E_hourglass", "J"}, {"E_contact", "J"},   {"W_external", "J"},
              {"E_total", "J"},    {"E_error", "J"},     {"E_error_rel", "-"}, {"E_eroded", "J"},
              {"eroded", "-"}};
}

void HistoryRecorder::add_probe(const HistoryProbe& p) {
  probes_.push_back(p);
  for (int c : p.components) {
    switch (p.kind) {
      case ProbeKind::Displacement:
        columns_.push_back({p.label + ".u" + kAxis[c], "m"});
        break;
      case ProbeKind::Velocity:
        columns_.push_back({p.label + ".v" + kAxis[c], "m/s"});
        break;
      case ProbeKind::Reaction:
        columns_.push_back({p.label + ".F" + kAxis[c], "N"});
        break;
      case ProbeKind::Stress:
        columns_.push_back({p.label + ".s" + kVoigt[c], "Pa"});
        break;
      case ProbeKind::Rigid:
      case ProbeKind::Sph:
        break;
    }
  }
  if (p.kind == ProbeKind::Sph)  // the particles' share of the energies, their extremes
    columns_.insert(columns_.end(), {{p.label + ".E_kinetic", "J"},
                                     {p.label + ".E_internal", "J"},
                                     {p.label + ".rho_min", "kg/m^3"},
                                     {p.label + ".rho_max", "kg/m^3"},
                                     {p.label + ".p_min", "Pa"},
                                     {p.label + ".p_max", "Pa"}});
  if (p.kind == ProbeKind::Rigid) {  // centre, velocity, acceleration, force, angular velocity
    const char* const what[5][2] = {
        {"", "m"}, {"v", "m/s"}, {"a", "m/s^2"}, {"F", "N"}, {"w", "rad/s"}};
    for (const auto& w : what)
      for (const char* ax : kAxis) columns_.push_back({p.label + "." + w[0] + ax, w[1]});
  }
}

void HistoryRecorder::restore_rows(std::vector<double> data) {
  if (columns_.empty() || data.size() % columns_.size() != 0)
    throw std::invalid_argument("history rows: " + std::to_string(data.size()) +
                                " values are not whole rows of " +
                                std::to_string(columns_.size()) + " columns");
  data_ = std::move(data);
}

int HistoryRecorder::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns_.size(); ++i)
    if (columns_[i].name == name) return static_cast<int>(i);
  return -1;
}

EnergyBalance HistoryRecorder::sample(Solver& s) {
  const EnergyBalance e = s.energy();
  const Model& m = s.model();
  data_.insert(data_.end(), {s.time(), static_cast<double>(s.cycle()), s.dt(), e.kinetic,
                             e.internal, e.hourglass, e.contact, e.external_work, e.total, e.error,
                             e.relative_error, e.eroded, static_cast<double>(e.num_eroded)});
  for (const HistoryProbe& p : probes_) {
    if (p.kind == ProbeKind::Sph) {
      const SphDiagnostics d = s.sph_diagnostics();
      data_.insert(data_.end(), {d.kinetic, d.internal, d.rho_min, d.rho_max, d.p_min, d.p_max});
      continue;
    }
    if (p.kind == ProbeKind::Rigid) {
      const auto b = static_cast<std::size_t>(p.set);
      const RigidBody& body = m.rigid_bodies[b];
      double pos[3], vel[3];
      s.rigid_state(b, pos, vel);
      data_.insert(data_.end(), {pos[0], pos[1], pos[2], vel[0], vel[1], vel[2], body.accel[0],
                                 body.accel[1], body.accel[2], body.force[0], body.force[1],
                                 body.force[2], body.omega[0], body.omega[1], body.omega[2]});
      continue;
    }
    double acc[6] = {0, 0, 0, 0, 0, 0};
    if (p.kind == ProbeKind::Stress) {
      // the volume-weighted mean over the set; a shell's stress is its mean through the
      // thickness (N / t) in global components, from its corotational frame at t_n, weighted
      // by its volume A t (engine/shells.hpp)
      const ElementSet& es = m.registry.element_sets[static_cast<std::size_t>(p.set)];
      double vsum = 0.0;
      for (const ElementRef& r : es.elems) {
        const auto i = static_cast<std::size_t>(r.index);
        if (r.group < 0) {
          const ShellGroup& g = m.shells[static_cast<std::size_t>(-1 - r.group)];
          double xs[4], ys[4], zs[4];
          for (std::size_t k = 0; k < 4; ++k) {
            double pos[3], vel[3];
            s.node_state(static_cast<std::size_t>(g.conn[k][i]), pos, vel);
            xs[k] = pos[0];
            ys[k] = pos[1];
            zs[k] = pos[2];
          }
          ShellFrame<double> f;
          shell_frame(xs, ys, zs, f);
          const Sym6<double> sig = shell_stress_global(g, i, -1, f);
          const double v = g.area[i] * g.control.thickness;
          const double* sv = &sig.xx;
          for (std::size_t c = 0; c < 6; ++c) acc[c] += v * sv[c];
          vsum += v;
          continue;
        }
        const HexGroup& g = m.groups[static_cast<std::size_t>(r.group)];
        for (std::size_t c = 0; c < 6; ++c) acc[c] += g.vol[i] * g.sig[c][i];
        vsum += g.vol[i];
      }
      for (double& a : acc) a = vsum > 0.0 ? a / vsum : 0.0;
    } else {
      const NodeSet& ns = m.registry.node_sets[static_cast<std::size_t>(p.set)];
      const NodeStore& n = m.nodes;
      for (std::int32_t j : ns.nodes) {
        const auto i = static_cast<std::size_t>(j);
        double pos[3], vel[3];
        s.node_state(i, pos, vel);
        if (p.kind == ProbeKind::Displacement) {
          acc[0] += pos[0] - n.x0[i];
          acc[1] += pos[1] - n.y0[i];
          acc[2] += pos[2] - n.z0[i];
        } else if (p.kind == ProbeKind::Velocity) {
          for (int d = 0; d < 3; ++d) acc[d] += vel[d];
        } else {
          acc[0] += n.rx[i];
          acc[1] += n.ry[i];
          acc[2] += n.rz[i];
        }
      }
      if (p.kind != ProbeKind::Reaction && !ns.nodes.empty())
        for (double& a : acc) a /= static_cast<double>(ns.nodes.size());
    }
    for (int c : p.components) data_.push_back(acc[c]);
  }
  return e;
}

}  // namespace blunt
