// io/bir_case.cpp -- the measurements of a projectile impact on the thorax: see io/bir_case.hpp.
#include "io/bir_case.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>

#include <fmt/format.h>

#include "engine/error.hpp"

namespace blunt {

namespace {

std::vector<double> column(const HistoryRecorder& h, const std::string& name) {
  const int c = h.column(name);
  if (c < 0)
    throw InputError("measurements: the histories have no column '" + name +
                     "' (a [thorax] scene with [thorax.impactor] records it)");
  std::vector<double> out(h.num_rows());
  for (std::size_t r = 0; r < out.size(); ++r) out[r] = h.at(r, static_cast<std::size_t>(c));
  return out;
}

// The component along a of a vector column triple NAME.<w>x, y, z.
std::vector<double> along(const HistoryRecorder& h, const std::string& prefix,
                          const std::array<double, 3>& a) {
  const char* const ax[3] = {"x", "y", "z"};
  std::vector<double> out(h.num_rows(), 0.0);
  for (std::size_t k = 0; k < 3; ++k) {
    if (a[k] == 0.0) continue;
    const std::vector<double> c = column(h, prefix + ax[k]);
    for (std::size_t r = 0; r < out.size(); ++r) out[r] += a[k] * c[r];
  }
  return out;
}

// The chest band's depth along the impact axis a at the midline (m, for each history row): the
// outer convex hull of the band nodes' current positions (x lateral, q = a . p the depth, smaller
// is more anterior) at x = 0, the smallest q of the chords that span x = 0 (io/bir_case.hpp).
std::vector<double> chest_band_depth(const HistoryRecorder& h, const ThoraxModel& thorax,
                                     double face0) {
  const auto& a = thorax.landmarks.impact_axis;
  const std::vector<std::int32_t>& band = thorax.landmarks.chestband_nodes;
  std::vector<std::vector<double>> ux(band.size()), uq(band.size());
  std::vector<double> x0(band.size()), q0(band.size());
  for (std::size_t k = 0; k < band.size(); ++k) {
    const std::string g = "chestband_" + std::to_string(k) + ".u";
    ux[k] = column(h, g + "x");
    uq[k] = along(h, g, a);
    if (band[k] < 0 || static_cast<std::size_t>(band[k]) >= thorax.nodes.size())
      throw InputError("measurements: chest-band node " + std::to_string(band[k]) +
                       " is not a node of the thorax");
    const auto& p = thorax.nodes[static_cast<std::size_t>(band[k])];
    x0[k] = p[0];
    q0[k] = a[0] * p[0] + a[1] * p[1] + a[2] * p[2];
  }
  std::vector<double> out(h.num_rows());
  for (std::size_t r = 0; r < out.size(); ++r) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < band.size(); ++i) {
      const double xi = x0[i] + ux[i][r], qi = q0[i] + uq[i][r];
      if (xi == 0.0) best = std::min(best, qi);
      if (!(xi < 0.0)) continue;
      for (std::size_t j = 0; j < band.size(); ++j) {
        const double xj = x0[j] + ux[j][r], qj = q0[j] + uq[j][r];
        if (!(xj > 0.0)) continue;
        best = std::min(best, qi + (qj - qi) * (-xi) / (xj - xi));
      }
    }
    if (!std::isfinite(best))
      throw InputError("measurements: the chest-band nodes do not span the midline");
    out[r] = best;
  }
  if (std::isfinite(face0)) {  // the band runs under the face: at least as deep as the face
    const std::vector<double> xi = along(h, "impactor.", a);
    for (std::size_t r = 0; r < out.size(); ++r)
      out[r] = std::max(out[r], face0 + xi[r] - xi.front());
  }
  return out;
}

}  // namespace

CaseMeasurements measure_case(const HistoryRecorder& h, const ThoraxModel& thorax, double mass,
                              double v0, double face0) {
  CaseMeasurements c;
  c.mass = mass;
  c.v0 = v0;
  c.D0 = thorax.landmarks.chest_depth;
  for (const auto& w : measure::plausibility_windows())
    if (std::abs(w.mass - mass) <= 0.01 * w.mass && std::abs(w.velocity - v0) <= 0.01 * w.velocity)
      c.case_id = std::string(1, w.case_id);
  const auto& a = thorax.landmarks.impact_axis;
  c.t = column(h, "time");
  if (c.t.size() < 3) throw InputError("measurements: fewer than 3 history rows");
  c.force_contact = along(h, "impactor.F", a);
  for (double& f : c.force_contact) f = -f;
  const std::vector<double> v = along(h, "impactor.v", a);
  {  // m (v_{r-1} - v_{r+1}) / (t_{r+1} - t_{r-1}) (bir_case.hpp)
    const std::size_t n = c.t.size();
    c.force_ma.resize(n);
    for (std::size_t r = 0; r < n; ++r) {
      const std::size_t lo = r > 0 ? r - 1 : 0, hi = r + 1 < n ? r + 1 : n - 1;
      double span = c.t[hi] - c.t[lo];
      // the first row: the impactor flew free before t_0 (the scenes start it at the skin), so
      // v_{-1} = v_0 at t_0 - (t_1 - t_0): half the first interval's mean force, not all of it
      // at t_0 (which the filter's start would carry back before the impact)
      if (r == 0) span *= 2.0;
      if (!(span > 0.0))
        throw InputError("measurements: history rows " + std::to_string(lo) + " and " +
                         std::to_string(hi) + " have the same time");
      c.force_ma[r] = mass * (v[lo] - v[hi]) / span;
    }
  }
  c.v_end = v.back();
  std::vector<double> v_uniform;
  const std::vector<double> us = along(h, "sternum_gauge.u", a);
  const std::vector<double> up = along(h, "spine_gauge.u", a);
  const std::vector<std::int32_t>& band = thorax.landmarks.chestband_nodes;
  c.chestband = !band.empty() && h.column("chestband_0.ux") >= 0;
  const std::vector<double> uc = c.chestband ? chest_band_depth(h, thorax, face0) : us;
  c.deflection.resize(c.t.size());
  c.deflection_sternum.resize(c.t.size());
  for (std::size_t r = 0; r < c.t.size(); ++r) {
    c.deflection[r] = uc[r] - uc.front() - up[r];
    c.deflection_sternum[r] = us[r] - up[r];
  }
  // The history rows are taken at the first cycle at or after each multiple of the history
  // interval, so they are not exactly evenly spaced: the channels are resampled (linearly) on
  // the uniform grid of the same number of points over the same span, which the J211 filter
  // needs.
  {
    const std::size_t n = c.t.size();
    const double t0 = c.t.front(), step = (c.t.back() - t0) / static_cast<double>(n - 1);
    if (!(step > 0.0)) throw InputError("measurements: the histories span no time");
    auto resample = [&](std::vector<double>& y) {
      y = measure::resample_uniform(c.t, y, t0, step, n);
    };
    resample(c.force_contact);
    resample(c.force_ma);
    resample(c.deflection);
    resample(c.deflection_sternum);
    std::vector<double> vu = v;
    resample(vu);
    for (std::size_t r = 0; r < n; ++r) c.t[r] = t0 + step * static_cast<double>(r);
    v_uniform = std::move(vu);
  }
  const double nyquist = 0.5 / measure::uniform_period(c.t);
  // J211 needs the design frequency 2.0775 CFC below Nyquist: lower the class if the
  // histories are sampled too coarsely for it (and say so in the summary)
  while (2.0775 * c.cfc_force >= 0.9 * nyquist && c.cfc_force > 60.0) c.cfc_force *= 0.6;
  c.force_contact_f = measure::cfc_filter(c.t, c.force_contact, c.cfc_force);
  c.force_ma_f = measure::cfc_filter(c.t, c.force_ma, c.cfc_force);
  c.vc = measure::viscous_criterion(c.t, c.deflection, c.D0, c.cfc_deflection, 1.0);
  c.force_peak = measure::peak(c.t, c.force_ma_f);
  c.force_contact_peak = measure::peak(c.t, c.force_contact_f);
  c.deflection_peak = measure::peak(c.t, c.vc.deflection);
  c.deflection_sternum = measure::cfc_filter(c.t, c.deflection_sternum, c.cfc_deflection);
  c.deflection_sternum_peak = measure::peak(c.t, c.deflection_sternum);
  c.impulse = measure::impulse(c.t, c.force_contact);
  if (std::abs(v0 - c.v_end) > 0.0)
    c.impulse_error = measure::impulse_error(c.t, c.force_contact, mass, v0 - c.v_end);
  if (std::abs(v0 * v0 - c.v_end * c.v_end) > 0.0)
    c.energy_error = measure::energy_error(c.t, c.force_contact, v_uniform, mass, v0, c.v_end);
  if (!c.case_id.empty())
    c.warnings = measure::plausibility_warnings(c.case_id, c.force_peak.value,
                                                c.deflection_peak.value);
  c.corridor_note = "corridor data not supplied";
  return c;
}

void score_case(CaseMeasurements& c, const std::string& dir) {
  c.corridor_note = "corridor data not supplied";
  if (dir.empty() || c.case_id.empty()) return;
  const corridor::CorridorSet set = corridor::find_corridors(dir, c.case_id);
  if (set.empty()) {
    c.corridor_note = "corridor data not supplied (no bir_" + c.case_id + "_*.csv in " + dir + ")";
    return;
  }
  std::string used;
  if (set.force) {
    c.force_score = corridor::score(*set.force, c.t, c.force_ma_f);
    used += set.force->path + " (" + set.force->provenance + ") ";
  }
  if (set.deflection) {
    c.deflection_score = corridor::score(*set.deflection, c.t, c.vc.deflection);
    used += set.deflection->path + " (" + set.deflection->provenance + ") ";
  }
  if (set.vc) {
    c.vc_score = corridor::score(*set.vc, c.t, c.vc.vc);
    used += set.vc->path + " (" + set.vc->provenance + ") ";
  }
  c.corridor_note = "corridors: " + used;
}

void write_measurements_csv(const CaseMeasurements& c, const std::string& path) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp);
    f << "# blunt measurements, case " << (c.case_id.empty() ? "(none)" : c.case_id)
      << "; impactor " << c.mass << " kg at " << c.v0 << " m/s; D0 = " << 1e3 * c.D0
      << " mm; force CFC " << c.cfc_force << ", deflection CFC " << c.cfc_deflection
      << "; VC = V * D / D0 (scale 1)\n";
    f << "time_ms,force_contact_kN,force_ma_kN,force_contact_cfc1000_kN,force_ma_cfc1000_kN,"
         "deflection_mm,deflection_cfc180_mm,velocity_mps,vc_mps,sternum_deflection_cfc180_mm\n";
    for (std::size_t r = 0; r < c.t.size(); ++r)
      f << fmt::format("{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g}\n",
                       1e3 * c.t[r], 1e-3 * c.force_contact[r], 1e-3 * c.force_ma[r],
                       1e-3 * c.force_contact_f[r], 1e-3 * c.force_ma_f[r], 1e3 * c.deflection[r],
                       1e3 * c.vc.deflection[r], c.vc.velocity[r], c.vc.vc[r],
                       1e3 * c.deflection_sternum[r]);
    if (!f) throw InputError(path + ": cannot write the measurements");
  }
  std::filesystem::rename(tmp, path);
}

std::string measurements_markdown(const CaseMeasurements& c) {
  std::string s;
  s += fmt::format("Impactor {:.4g} g at {:.4g} m/s{}; D0 (external chest depth at the impact "
                   "level) {:.1f} mm.\n\n",
                   1e3 * c.mass, c.v0,
                   c.case_id.empty() ? "" : " (Bir 2004 case " + c.case_id + ")", 1e3 * c.D0);
  s += "| measurement | value | time |\n|---|---:|---:|\n";
  s += fmt::format("| peak force, impactor m·Δv/Δt (CFC {:g}) | {:.3f} kN | {:.3f} ms |\n",
                   c.cfc_force, 1e-3 * c.force_peak.value, 1e3 * c.force_peak.time);
  s += fmt::format("| peak force, sampled contact force (CFC {:g}) | {:.3f} kN | {:.3f} ms |\n",
                   c.cfc_force, 1e-3 * c.force_contact_peak.value,
                   1e3 * c.force_contact_peak.time);
  s += fmt::format("| peak deflection, {} (CFC {:g}) | {:.2f} mm | {:.3f} ms |\n",
                   c.chestband ? "chest band" : "sternum", c.cfc_deflection,
                   1e3 * c.deflection_peak.value, 1e3 * c.deflection_peak.time);
  if (c.chestband)
    s += fmt::format("| peak deflection, sternum bone (CFC {:g}) | {:.2f} mm | {:.3f} ms |\n",
                     c.cfc_deflection, 1e3 * c.deflection_sternum_peak.value,
                     1e3 * c.deflection_sternum_peak.time);
  s += fmt::format("| VCmax (V·D/D0, scale 1) | {:.3f} m/s | {:.3f} ms |\n", c.vc.vc_max,
                   1e3 * c.vc.t_vc_max);
  s += fmt::format("| impulse of the contact force | {:.4f} N·s | |\n", c.impulse);
  s += fmt::format("| impactor speed at the end | {:.3f} m/s | {:.3f} ms |\n\n", c.v_end,
                   1e3 * c.t.back());
  s += fmt::format("Checks of the sampled contact force: its impulse against m·Δv {:+.2f} %; its "
                   "work against the impactor's kinetic-energy loss {:+.2f} % (the sampling "
                   "aliases the contact's cycle-to-cycle chatter: the peak force is taken from "
                   "m·Δv/Δt).\n\n",
                   100.0 * c.impulse_error, 100.0 * c.energy_error);
  s += "Corridors: " + c.corridor_note + ".\n";
  auto row = [&](const char* what, const std::optional<corridor::CorridorScore>& sc) {
    if (!sc) return;
    s += fmt::format("- {}: {:.0f} % inside, peak error {:+.1f} % at {:+.3f} ms; ISO/TS 18571 "
                     "rating {:.3f} ({}; corridor {:.2f}, phase {:.2f}, magnitude {:.2f}, slope "
                     "{:.2f})\n",
                     what, 100.0 * sc->inside_fraction, 100.0 * sc->peak_error,
                     1e3 * sc->peak_time_error, sc->iso.total, corridor::grade_name(sc->iso.grade),
                     sc->iso.corridor, sc->iso.phase, sc->iso.magnitude, sc->iso.slope);
  };
  row("force", c.force_score);
  row("deflection", c.deflection_score);
  row("VC", c.vc_score);
  if (!c.case_id.empty()) {
    s += "\nPlausibility windows of bir2004.md (general knowledge of these tests, NOT corridors, "
         "NOT validation): ";
    s += c.warnings.empty() ? "no warning.\n" : "\n";
    for (const std::string& w : c.warnings) s += "- warning: " + w + "\n";
  }
  return s;
}

}  // namespace blunt
