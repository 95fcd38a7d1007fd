// io/bir_case.hpp -- the measurements of the field for a projectile on the thorax (issue 8):
// from the histories of a [thorax] scene with an impactor (io/thorax_scene.hpp), the impactor
// force, the sternum deflection, the viscous criterion, their peaks, the impulse and energy
// checks, the plausibility warnings of bir2004.md and, when corridor files are supplied, the
// corridor scores (io/corridor.hpp).
//
// Signals (SI; `a` the unit impact axis, the direction the impactor travels):
//   force_ma(t)      = -m dv/dt . a    the impactor's force from its deceleration, as the mean
//                                      over the neighbouring history intervals: m (v_{r-1} -
//                                      v_{r+1}) / (t_{r+1} - t_{r-1}) (at the start v_{-1} = v_0:
//                                      the impactor flies free before t_0; the end one-sided). The
//                                      peak force (force_peak) and the force corridor use it.
//   force_contact(t) = -F_imp . a      the contact force of the thorax on the impactor at the
//                                      sampled cycle (positive while it pushes the impactor back)
// Why the mean: the penalty contact force of the light skin nodes on the impactor chatters from
// cycle to cycle, and a history row samples one cycle in some twenty, so the sampled force (and
// m a at that cycle) aliases the chatter: case A's sampled peak moved from 3.10 to 2.82 kN
// between two runs whose impactor velocities agreed to four digits throughout. The velocity
// integrates every cycle's force, so its differences are the exact mean force over the interval
// (a box filter of 2 intervals, 40 us in the Bir scenes: its first zero at 25 kHz, far above
// CFC 1000's 1.65 kHz), as an accelerometer's finite bandwidth sees it.
//   deflection(t)    = (u_sternum - u_spine) . a   the mean displacement of the sternum gauge's
//                                      nodes (a band of the sternum at the impact level) relative
//                                      to the spine gauge's at the same level (a chest-band-like
//                                      measure), positive in compression
//   VC(t)            = V C, V = dD/dt of the CFC 180-filtered deflection, C = D / D0, scale 1,
//                      D0 the model's own external chest depth at the impact level (the SurHUByx
//                      convention and the cadaver one of Bir 2004; io/measure.hpp)
// The force channels are also given CFC 1000-filtered (SAE J211's class for thorax loads);
// the peaks are taken on the filtered channels.
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "engine/history.hpp"
#include "io/corridor.hpp"
#include "io/measure.hpp"
#include "scenes/thorax.hpp"

namespace blunt {

struct CaseMeasurements {
  std::string case_id;  // "A", "B", "C" when the impactor matches a Bir case, else ""
  double mass = 0.0;    // impactor, kg
  double v0 = 0.0;      // initial speed, m/s
  double v_end = 0.0;   // speed along the axis at the end, m/s (negative: rebounding)
  double D0 = 0.0;      // m
  double cfc_force = 1000.0, cfc_deflection = 180.0;
  std::vector<double> t;              // s
  std::vector<double> force_contact;  // N, unfiltered, sampled
  std::vector<double> force_ma;       // N, unfiltered, the interval mean
  std::vector<double> force_contact_f, force_ma_f;  // N, CFC 1000
  // The deflection (bir2004.md): the chest band's, relative to the spine (spine_gauge) along the
  // impact axis. Bir et al. measured it with chest bands around the thorax at the impact level, so
  // it includes the compression of the soft tissue over the sternum. A band is a tensioned strip:
  // it bridges a dent of the skin, so its contour at the midline is the outer convex hull of the
  // skin's section there (the chestband_<k> gauges, the skin's surface nodes of the impact-level
  // ring near the midline, ThoraxLandmarks::chestband_nodes), evaluated on the impact axis (x = 0
  // of the body frame), and pushed in by the projectile's face where that lies deeper (the band
  // runs under the face): the face's own position while in contact. The bone's own deflection
  // (sternum_gauge relative to the spine) is kept beside it. Histories without chest-band gauges
  // (older runs) fall back to the sternum's.
  std::vector<double> deflection;     // m, unfiltered
  measure::VcResult vc;               // filtered deflection, V, C, VC
  measure::Peak force_peak;          // of force_ma_f (the interval-mean force)
  measure::Peak force_contact_peak;  // of force_contact_f (sampled: aliased chatter)
  measure::Peak deflection_peak;
  bool chestband = false;                  // the deflection is the chest band's
  std::vector<double> deflection_sternum;  // m, CFC 180: the sternum's, relative to the spine
  measure::Peak deflection_sternum_peak;
  double impulse = 0.0;        // of the contact force, N s
  double impulse_error = 0.0;  // against m (v0 - v_end)
  double energy_error = 0.0;   // the work of the contact force against the impactor's KE loss
  std::vector<std::string> warnings;  // plausibility (not validation)
  std::optional<corridor::CorridorScore> force_score, deflection_score, vc_score;
  std::string corridor_note;  // "corridor data not supplied" or the files used
};

// Throws InputError when the histories lack the impactor or the gauges (a scene without
// [thorax.impactor]). face0: the depth a . x of the impactor's front face at t = 0 (m), which
// the chest band cannot pass (it lies under the face); NaN: no face taken into account.
CaseMeasurements measure_case(const HistoryRecorder& h, const ThoraxModel& thorax, double mass,
                              double v0,
                              double face0 = std::numeric_limits<double>::quiet_NaN());

// Scores the case against the corridor files of `dir` (bir_<case>_<signal>.csv); an empty dir or
// no files: corridor_note says that corridor data were not supplied.
void score_case(CaseMeasurements& c, const std::string& dir);

// measurements.csv: time_ms, force_contact_kN, force_ma_kN, force_contact_cfc1000_kN,
// force_ma_cfc1000_kN, deflection_mm, deflection_cfc180_mm, velocity_mps, vc_mps.
void write_measurements_csv(const CaseMeasurements& c, const std::string& path);

// A plain-text (Markdown) summary: peaks and times, VCmax, D0, the checks, warnings, scores.
std::string measurements_markdown(const CaseMeasurements& c);

}  // namespace blunt
