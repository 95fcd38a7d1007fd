// io/report.cpp -- the validation report: see io/report.hpp.
#include "io/report.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "io/run.hpp"

namespace blunt {

double sph_pass_seconds(const std::vector<PassStat>& passes) {
  double s = 0.0;
  for (const PassStat& p : passes)
    if (p.name.rfind("sph.", 0) == 0) s += p.seconds;
  return s;
}

double paper_cpu_seconds(const std::string& case_name, const std::string& variant) {
  // Chaufer et al. 2023, Table 4 (surhubyx.md): CPU time of HUByx / SurHUByx in Radioss
  const double h = 3600.0, min = 60.0;
  const bool hubyx = variant == "hubyx";
  if (case_name == "A") return hubyx ? 13 * h : 10 * h;
  if (case_name == "B") return hubyx ? 15 * h + 20 * min : 7 * h + 45 * min;
  if (case_name == "C") return hubyx ? 12 * h + 30 * min : 6 * h + 45 * min;
  return 0.0;
}

double paper_end_time(const std::string& case_name) {
  // the simulated times of the SurHUByx paper (surhubyx.md, validation cases)
  if (case_name == "A") return 6e-3;
  if (case_name == "B") return 10e-3;
  if (case_name == "C") return 8e-3;
  return 0.0;
}

namespace {

std::string duration(double s) {
  if (s >= 3600.0) return fmt::format("{:.0f} h {:02.0f} min", std::floor(s / 3600.0),
                                      std::floor(std::fmod(s, 3600.0) / 60.0));
  if (s >= 60.0) return fmt::format("{:.0f} min {:02.0f} s", std::floor(s / 60.0), std::fmod(s, 60.0));
  return fmt::format("{:.1f} s", s);
}

// Whether a run covered its case's whole simulated time and completed.
bool whole_case(const CaseRun& r) {
  const double full = paper_end_time(r.name);
  return full > 0.0 && std::abs(r.end_time - full) <= 0.01 * full && !r.failed;
}

}  // namespace

std::string cost_study_markdown(const std::vector<CaseRun>& runs) {
  struct Pair {
    const CaseRun *h = nullptr, *s = nullptr;
  };
  std::vector<std::pair<std::string, Pair>> cases;  // in the order of the runs
  for (const CaseRun& r : runs) {
    if (!whole_case(r) || (r.variant != "hubyx" && r.variant != "surhubyx")) continue;
    auto it = std::find_if(cases.begin(), cases.end(), [&](const auto& c) { return c.first == r.name; });
    if (it == cases.end()) it = cases.insert(cases.end(), {r.name, Pair{}});
    (r.variant == "hubyx" ? it->second.h : it->second.s) = &r;
  }
  cases.erase(std::remove_if(cases.begin(), cases.end(),
                             [](const auto& c) { return !c.second.h || !c.second.s; }),
              cases.end());
  if (cases.empty()) return {};
  const CaseRun &h0 = *cases.front().second.h, &s0 = *cases.front().second.s;
  std::string s = "\n## Cost study: HUByx-like against SurHUByx-like (the paper's Table 4)\n\n";
  s += "| | HUByx-like (blunt) | SurHUByx-like (blunt) | HUByx (paper) | SurHUByx FEM (paper) |\n"
       "|---|---:|---:|---:|---:|\n";
  s += fmt::format("| shell elements | {} | {} | 77 800 | 0 |\n", h0.shells, s0.shells);
  s += fmt::format("| brick elements | {} | {} | 36 600 | 37 000 |\n", h0.elements - h0.shells,
                   s0.elements - s0.shells);
  s += fmt::format("| SPH particles | {} | {} | 109 000 | 26 265 |\n", h0.particles, s0.particles);
  for (const auto& [name, p] : cases)
    s += fmt::format("| time, case {} ({:.0f} ms simulated) | {} | {} | {} | {} |\n", name,
                     1e3 * paper_end_time(name), duration(p.h->wall), duration(p.s->wall),
                     duration(paper_cpu_seconds(name, "hubyx")),
                     duration(paper_cpu_seconds(name, "surhubyx")));
  s += "\n| case | cost ratio HUByx / SurHUByx (blunt) | (paper) | saving (blunt) | (paper) | "
       "cycles | dt [us] | ms per cycle |\n|---|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& [name, p] : cases) {
    const double rb = p.h->wall / p.s->wall;
    const double rp = paper_cpu_seconds(name, "hubyx") / paper_cpu_seconds(name, "surhubyx");
    auto per_cycle = [](const CaseRun& r) {
      return r.cycles > 0 ? 1e3 * r.wall / static_cast<double>(r.cycles) : 0.0;
    };
    s += fmt::format("| {} | {:.2f} | {:.2f} | {:.0f} % | {:.0f} % | {} / {} | {:.3f} / {:.3f} | "
                     "{:.1f} / {:.1f} |\n",
                     name, rb, rp, 100.0 * (1.0 - 1.0 / rb), 100.0 * (1.0 - 1.0 / rp),
                     p.h->cycles, p.s->cycles, 1e6 * p.h->dt_first, 1e6 * p.s->dt_first,
                     per_cycle(*p.h), per_cycle(*p.s));
  }
  s += "\nCycles, time step and ms per cycle: HUByx-like / SurHUByx-like. blunt's times are wall "
       "times on the run's threads, the paper's Radioss CPU times (machine and cores not "
       "stated); the ratios compare like with like within each. The target of issue 9 is a "
       "ratio of at least 2.5 on every case (a saving above 60 %).\n";
  s += "\nThe twins' responses (the paper calls them twins with different dynamic responses):\n\n"
       "| case | peak force [kN] HUByx-like / SurHUByx-like | difference | peak deflection [mm] | "
       "difference | VCmax [m/s] | difference |\n|---|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& [name, p] : cases) {
    auto diff = [](double a, double b) {
      return b != 0.0 ? fmt::format("{:+.0f} %", 100.0 * (a / b - 1.0)) : std::string("-");
    };
    const CaseMeasurements &mh = p.h->m, &ms = p.s->m;
    s += fmt::format("| {} | {:.2f} / {:.2f} | {} | {:.1f} / {:.1f} | {} | {:.3f} / {:.3f} | {} |\n",
                     name, 1e-3 * mh.force_peak.value, 1e-3 * ms.force_peak.value,
                     diff(mh.force_peak.value, ms.force_peak.value),
                     1e3 * mh.deflection_peak.value, 1e3 * ms.deflection_peak.value,
                     diff(mh.deflection_peak.value, ms.deflection_peak.value), mh.vc.vc_max,
                     ms.vc.vc_max, diff(mh.vc.vc_max, ms.vc.vc_max));
  }
  return s;
}

std::string validation_report(const std::vector<CaseRun>& runs, const ReportInfo& info) {
  std::string s = "# " + info.title + "\n\n";
  s += fmt::format("blunt {} (git {}), {}, {}.\n\n", info.version, info.git_rev, info.machine,
                   info.date);
  s += "Cases (Bir et al. 2004, J Biomech 37:73-79; shared/reference/bir2004.md): rigid "
       "cylindrical projectiles of 37 mm diameter on the sternum at mid-height, antero-posterior. "
       "Force: the impactor's mass times its mean deceleration over the history intervals "
       "(m·Δv/Δt, CFC 1000; the sampled contact force aliases the contact's cycle-to-cycle "
       "chatter); deflection: a chest band's at the "
       "impact level (the outer hull of the skin across the midline, pushed in by the "
       "projectile's face) relative to the spine (CFC 180; Bir et al. measured it with chest "
       "bands, so it includes the soft tissue over the sternum), with the sternum bone's own "
       "deflection beside it; VC = V·D/D0 with D0 the model's external chest "
       "depth there (scale 1).\n\n";
  if (info.corridors.empty())
    s += "**Corridor data not supplied**: the numeric Bir corridors are not available to the "
         "project (bir2004.md), so no result below is called \"inside the corridors\". The "
         "plausibility windows are general-knowledge ranges that only flag gross errors. Give "
         "digitised corridors with `--corridors DIR` (files `bir_<case>_<signal>.csv`, "
         "io/corridor.hpp).\n\n";
  else
    s += "Corridors from `" + info.corridors + "` (provenance per file below).\n\n";

  s += "## Summary\n\n";
  s += "| case | impactor | model | peak force [kN] | at [ms] | peak deflection [mm] | at [ms] "
       "| sternum bone [mm] | VCmax [m/s] | energy error | status |\n"
       "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---|\n";
  for (const CaseRun& r : runs)
    s += fmt::format("| {} | {:.4g} g, {:.4g} m/s | {} {} | {:.2f} | {:.2f} | {:.1f} | {:.2f} | "
                     "{:.1f} | {:.3f} | {:+.2f} % | {} |\n",
                     r.name, 1e3 * r.m.mass, r.m.v0, r.variant, r.resolution,
                     1e-3 * r.m.force_peak.value, 1e3 * r.m.force_peak.time,
                     1e3 * r.m.deflection_peak.value, 1e3 * r.m.deflection_peak.time,
                     1e3 * r.m.deflection_sternum_peak.value, r.m.vc.vc_max,
                     100.0 * r.energy.relative_error,
                     r.failed ? "FAILED: " + r.failure : std::string("completed"));

  s += "\n## Cost\n\n";
  s += "| case | variant | elements | particles | simulated | cycles | dt first / last [us] | "
       "dt set by | threads | wall | ns per element-cycle | ns per particle-cycle (SPH passes) "
       "| paper CPU time (Radioss) | paper / blunt |\n"
       "|---|---|---:|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|\n";
  bool partial = false;
  for (const CaseRun& r : runs) {
    // the paper's time is for the whole case: no ratio for a run cut short
    const bool whole = whole_case(r);
    partial = partial || !whole;
    const double paper = whole ? paper_cpu_seconds(r.name, r.variant) : 0.0;
    const double ec = static_cast<double>(r.cycles) * static_cast<double>(r.elements);
    const double pc = static_cast<double>(r.cycles) * static_cast<double>(r.particles);
    const double sph = sph_pass_seconds(r.passes);
    s += fmt::format("| {} | {} | {} | {} | {:.3g} ms | {} | {:.3f} / {:.3f} | {} | {} | {} | "
                     "{:.0f} | {} | {} | {} |\n",
                     r.name, r.variant, r.elements, r.particles, 1e3 * r.end_time, r.cycles,
                     1e6 * r.dt_first, 1e6 * r.dt_last, r.dt_part.empty() ? "-" : r.dt_part,
                     r.threads, duration(r.wall), ec > 0 ? 1e9 * r.wall / ec : 0.0,
                     pc > 0 ? fmt::format("{:.0f}", 1e9 * sph / pc) : std::string("-"),
                     paper > 0 ? duration(paper) : "-",
                     paper > 0 && r.wall > 0 ? fmt::format("{:.0f}x", paper / r.wall) : "-");
  }
  if (partial)
    s += "\nA run that did not cover the case's whole simulated time (6, 10, 8 ms) has no "
         "comparison with the paper.\n";
  s += "\nNo mass scaling: every run takes the stable step of its model (`dt set by`: the part "
       "with the smallest element step at the first cycle). ns per element-cycle is the whole "
       "wall time over elements (hexahedra and shells) x cycles.\n";
  s += "\nThe paper's times are CPU times on an unstated machine and core count, for models of "
       "37 000 bricks and 26 265 particles (SurHUByx) or 77 800 shells, 36 600 bricks and "
       "109 000 particles (HUByx); blunt's are wall times of its own procedural models on the "
       "threads given. The ratio compares orders of magnitude, not like with like.\n";
  s += cost_study_markdown(runs);

  for (const CaseRun& r : runs) {
    s += fmt::format("\n## Case {} ({} thorax)\n\n", r.name, r.variant);
    s += fmt::format("Scene `{}`, output `{}/`.\n\n", r.scene, r.dir);
    s += measurements_markdown(r.m);
    s += "\n";
    for (const std::string& p : r.plots) s += "![" + p + "](" + p + ")\n";
    s += fmt::format("\nEnergy at the end: kinetic {:.4g} J (particles {:.4g}), internal {:.4g} J "
                     "(particles {:.4g}, eroded {:.4g}, {} eroded elements), hourglass {:.4g} J, "
                     "contact {:.4g} J, external work {:.4g} J; balance error {:.4g} J "
                     "({:+.3f} %).\n\n",
                     r.energy.kinetic, r.energy.sph_kinetic, r.energy.internal,
                     r.energy.sph_internal, r.energy.eroded, r.energy.num_eroded,
                     r.energy.hourglass, r.energy.contact, r.energy.external_work, r.energy.error,
                     100.0 * r.energy.relative_error);
    // the usual quality check of one-point elements: hourglass energy within ~10 % of the
    // energy put in (here the impactor's kinetic energy)
    const double e_in = 0.5 * r.m.mass * r.m.v0 * r.m.v0;
    if (e_in > 0.0 && r.energy.hourglass > 0.1 * e_in)
      s += fmt::format("- warning: hourglass energy {:.3g} J is {:.0f} % of the impactor's {:.3g} J "
                       "(above the usual 10 %): the one-point elements deform much in "
                       "hourglass modes (in the thorax, those under the impactor); the response "
                       "is not converged until a finer mesh there or a better element "
                       "formulation brings it down (the table below gives the parts; in the "
                       "thorax `[thorax] ring_refinement`, `muscle_layers` and `skin_layers` "
                       "refine the muscle and skin alone, and bench/README.md shows the peak "
                       "forces of cases A and B falling with them, not yet converged).\n\n",
                       r.energy.hourglass, 100.0 * r.energy.hourglass / e_in, e_in);
    if (const double pe = part_energy_total(r.parts); pe > 0.0) {
      s += "| part | elements | internal [J] | hourglass [J] | hourglass / internal |\n"
           "|---|---:|---:|---:|---:|\n";
      for (const PartEnergy& p : r.parts)
        s += fmt::format("| {} | {} | {:.4g} | {:.4g} | {}{} |\n", p.name, p.elements, p.internal,
                         p.hourglass, hourglass_share_text(p),
                         hourglass_dominated(p, pe) ? " (above 10 %)" : "");
      s += "\n";
    }
    double total = 0.0;
    for (const PassStat& p : r.passes) total += p.seconds;
    s += "| pass | calls | time [s] | share | us per cycle |\n|---|---:|---:|---:|---:|\n";
    for (const PassStat& p : r.passes)
      if (p.calls > 0)
        s += fmt::format("| {} | {} | {:.3f} | {:.1f} % | {:.1f} |\n", p.name, p.calls, p.seconds,
                         total > 0 ? 100.0 * p.seconds / total : 0.0,
                         r.cycles > 0 ? 1e6 * p.seconds / static_cast<double>(r.cycles) : 0.0);
  }
  return s;
}

}  // namespace blunt
