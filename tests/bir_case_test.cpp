// The measurements of a projectile impact on the thorax (io/bir_case.hpp) on synthetic histories
// with closed-form answers: a half-sine force on the impactor and a sinusoidal deflection.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "engine/error.hpp"
#include "io/bir_case.hpp"
#include "io/report.hpp"

namespace blunt {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Synthetic {
  double m = 0.14, v0 = 20.0, F0 = 3000.0, T = 2e-3;  // half-sine force F0 sin(pi t / T)
  double A = 0.02, w = kPi / 6e-3;                    // deflection A sin(w t)
  double A_bone = 0.012;  // the sternum bone's (with a chest band: the soft tissue takes the rest)
  // a chest band of three skin nodes across the midline (thorax() below): the left one pushed in
  // by A sin(w t), the right one by A/2 sin(w t), the middle one 3 mm behind their chord (a
  // dent the band bridges), so the band's contour at the midline moves by 3/4 A sin(w t)
  bool chestband = false;
  double D0 = 0.25;
  double dt = 1e-5, t_end = 6e-3;
  // aliased chatter: the sampled contact force and acceleration carry a 700 Hz modulation of
  // this relative amplitude (inside CFC 1000's pass band) that the velocity does not
  double chatter = 0.0;
};

// Histories as a [thorax.impactor] scene records them: the impactor travels along -y.
HistoryRecorder histories(const Synthetic& s) {
  HistoryRecorder h;
  HistoryProbe imp;
  imp.kind = ProbeKind::Rigid;
  imp.set = 0;
  imp.label = "impactor";
  h.add_probe(imp);
  std::vector<const char*> gauges = {"sternum_gauge", "spine_gauge"};
  if (s.chestband) gauges.insert(gauges.begin(), {"chestband_0", "chestband_1", "chestband_2"});
  for (const char* name : gauges) {
    HistoryProbe p;
    p.kind = ProbeKind::Displacement;
    p.components = {0, 1, 2};
    p.label = name;
    h.add_probe(p);
  }
  const std::size_t nc = h.columns().size();
  const auto col = [&](const char* n) { return static_cast<std::size_t>(h.column(n)); };
  const std::size_t n = static_cast<std::size_t>(std::llround(s.t_end / s.dt)) + 1;
  std::vector<double> data(n * nc, 0.0);
  for (std::size_t r = 0; r < n; ++r) {
    const double t = static_cast<double>(r) * s.dt;
    const double f = (t < s.T ? s.F0 * std::sin(kPi * t / s.T) : 0.0) *
                     (1.0 + s.chatter * std::sin(2.0 * kPi * 700.0 * t));
    const double dv = s.F0 * s.T / (kPi * s.m) * (1.0 - std::cos(kPi * std::min(t, s.T) / s.T));
    double* row = &data[r * nc];
    row[col("time")] = t;
    row[col("impactor.Fy")] = f;         // the thorax pushes the impactor back (+y)
    row[col("impactor.ay")] = f / s.m;   // decelerating
    row[col("impactor.vy")] = -(s.v0 - dv);
    row[col("sternum_gauge.uy")] = -(s.chestband ? s.A_bone : s.A) * std::sin(s.w * t);  // -y
    if (s.chestband) {
      row[col("chestband_0.uy")] = -s.A * std::sin(s.w * t);
      row[col("chestband_1.uy")] = -0.75 * s.A * std::sin(s.w * t);
      row[col("chestband_2.uy")] = -0.5 * s.A * std::sin(s.w * t);
    }
    row[col("spine_gauge.uy")] = 0.0;
  }
  h.restore_rows(std::move(data));
  return h;
}

ThoraxModel thorax(const Synthetic& s) {
  ThoraxModel t;
  t.landmarks.impact_axis = {0.0, -1.0, 0.0};
  t.landmarks.chest_depth = s.D0;
  if (s.chestband) {
    t.nodes = {{-0.01, 0.1, 0.0}, {0.0, 0.097, 0.0}, {0.01, 0.1, 0.0}};
    t.landmarks.chestband_nodes = {0, 1, 2};
  }
  return t;
}

TEST(BirCase, ClosedFormPeaksImpulseAndVc) {
  const Synthetic s;
  const CaseMeasurements c = measure_case(histories(s), thorax(s), s.m, s.v0);
  EXPECT_EQ(c.case_id, "A");  // 140 g at 20 m/s
  // the force channels (CFC 1000 on a 250 Hz half sine: the peak within 1 %)
  EXPECT_NEAR(c.force_peak.value, s.F0, 0.01 * s.F0);
  EXPECT_NEAR(c.force_peak.time, 0.5 * s.T, 2e-5);
  EXPECT_NEAR(c.force_contact_peak.value, s.F0, 0.01 * s.F0);
  // impulse of the half sine 2 F0 T / pi, against m dv: the same, so the check is ~0
  EXPECT_NEAR(c.impulse, 2.0 * s.F0 * s.T / kPi, 1e-4 * s.F0 * s.T);
  EXPECT_LT(std::abs(c.impulse_error), 1e-3);
  EXPECT_LT(std::abs(c.energy_error), 1e-3);
  // deflection and VC: VCmax = A^2 w / (2 D0) at w t = pi / 4 (CFC 180 at 83 Hz: gain 0.99+)
  EXPECT_NEAR(c.deflection_peak.value, s.A, 0.01 * s.A);
  const double vc_max = s.A * s.A * s.w / (2.0 * s.D0);
  EXPECT_NEAR(c.vc.vc_max, vc_max, 0.02 * vc_max);
  EXPECT_NEAR(c.vc.t_vc_max, kPi / 4.0 / s.w, 5e-5);
  EXPECT_EQ(c.corridor_note, "corridor data not supplied");
}

// The peak force comes from the velocity's differences (the mean force over the intervals), so
// the aliased chatter of the sampled contact force does not reach it; the sampled channel keeps
// it, and its impulse check shows it.
TEST(BirCase, PeakForceFromTheVelocityIgnoresSampledChatter) {
  Synthetic s;
  s.chatter = 0.3;
  const CaseMeasurements c = measure_case(histories(s), thorax(s), s.m, s.v0);
  EXPECT_NEAR(c.force_peak.value, s.F0, 0.01 * s.F0);
  EXPECT_NEAR(c.force_peak.time, 0.5 * s.T, 2e-5);
  EXPECT_GT(std::abs(c.force_contact_peak.value / s.F0 - 1.0), 0.05);
  EXPECT_GT(std::abs(c.impulse_error), 0.01);
}

// With a chest-band gauge the deflection (and VC) is the chest band's, the bone's beside it;
// without one (older histories) the sternum's alone, as above.
TEST(BirCase, ChestBandDeflectionWithTheBoneBesideIt) {
  Synthetic s;
  s.chestband = true;
  const CaseMeasurements c = measure_case(histories(s), thorax(s), s.m, s.v0);
  EXPECT_TRUE(c.chestband);
  const double band = 0.75 * s.A;
  EXPECT_NEAR(c.deflection_peak.value, band, 0.01 * band);
  EXPECT_NEAR(c.deflection_sternum_peak.value, s.A_bone, 0.01 * s.A_bone);
  const double vc_max = band * band * s.w / (2.0 * s.D0);
  EXPECT_NEAR(c.vc.vc_max, vc_max, 0.02 * vc_max);
  EXPECT_NE(measurements_markdown(c).find("sternum bone"), std::string::npos);
  // with the projectile's face, which moves by A sin(w t) (the synthetic impactor does not move:
  // its track is written here), starting on the band: the band is pushed to the face
  {
    HistoryRecorder h = histories(s);
    const auto yc = static_cast<std::size_t>(h.column("impactor.y"));
    const auto tc = static_cast<std::size_t>(h.column("time"));
    std::vector<double> rows;
    for (std::size_t r = 0; r < h.num_rows(); ++r)
      for (std::size_t k = 0; k < h.columns().size(); ++k)
        rows.push_back(k == yc ? -s.A * std::sin(s.w * h.at(r, tc)) : h.at(r, k));
    h.restore_rows(std::move(rows));
    const CaseMeasurements f = measure_case(h, thorax(s), s.m, s.v0, -0.1);  // face at y = 0.1
    EXPECT_NEAR(f.deflection_peak.value, s.A, 0.01 * s.A);
  }
  s.chestband = false;
  const CaseMeasurements b = measure_case(histories(s), thorax(s), s.m, s.v0);
  EXPECT_FALSE(b.chestband);
  EXPECT_NEAR(b.deflection_sternum_peak.value, b.deflection_peak.value, 1e-12);
}

TEST(BirCase, MissingColumnsAreAnError) {
  HistoryRecorder h;  // only the energy columns
  EXPECT_THROW(measure_case(h, ThoraxModel{}, 0.14, 20.0), InputError);
}

TEST(BirCase, CsvAndReportCarryTheNumbers) {
  const Synthetic s;
  CaseMeasurements c = measure_case(histories(s), thorax(s), s.m, s.v0);
  score_case(c, "");  // no corridors
  const auto path = std::filesystem::temp_directory_path() / "blunt_bir_case_test.csv";
  write_measurements_csv(c, path.string());
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("# blunt measurements, case A", 0), 0u);
  std::getline(in, line);
  EXPECT_EQ(line.rfind("time_ms,force_contact_kN,force_ma_kN", 0), 0u);
  std::size_t rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, c.t.size());
  std::filesystem::remove(path);
  CaseRun run;
  run.name = "A";
  run.variant = "surhubyx";
  run.m = c;
  run.wall = 100.0;
  run.end_time = 6e-3;  // the whole case: compared with the paper
  run.cycles = 1000;
  run.elements = 37000;
  run.particles = 26000;
  run.dt_part = "ribs";
  run.passes = {{"hex.internal_force", 1000, 40.0}, {"sph.rate", 1000, 13.0},
                {"sph.force", 1000, 13.0}};
  run.parts = {{"muscle", 8000, 5.0, 2.5}, {"ribs", 12000, 1.0, 0.05}};
  ReportInfo info;
  const std::string md = validation_report({run}, info);
  EXPECT_NE(md.find("No mass scaling"), std::string::npos);
  // the element energies by part, the hourglass-dominated ones marked
  EXPECT_NE(md.find("| muscle | 8000 | 5 | 2.5 | 50.0 % (above 10 %) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| ribs | 12000 | 1 | 0.05 | 5.0 % |"), std::string::npos) << md;
  // dt set by the ribs; 26 s of SPH passes over 1000 cycles of 26 000 particles: 1000 ns
  EXPECT_NE(md.find("| ribs | 1 | 1 min 40 s | 2703 | 1000 |"), std::string::npos) << md;
  EXPECT_NE(md.find("Corridor data not supplied"), std::string::npos);
  EXPECT_NE(md.find("360x"), std::string::npos);  // the paper's 10 h for case A over 100 s
  EXPECT_DOUBLE_EQ(paper_cpu_seconds("B", "hubyx"), 15 * 3600.0 + 20 * 60.0);
  run.end_time = 2e-3;  // cut short: no comparison
  const std::string partial = validation_report({run}, info);
  EXPECT_EQ(partial.find("360x"), std::string::npos);
  EXPECT_NE(partial.find("has no comparison with the paper"), std::string::npos);
  EXPECT_EQ(partial.find("Cost study"), std::string::npos);  // one variant: no study
}

// The cost study pairs the two variants' whole runs of a case: sizes, times, the ratio against
// the paper's and the response difference; a case run on one variant only has no row.
TEST(BirCase, CostStudyPairsTheVariantsOfEachCase) {
  const Synthetic s;
  CaseMeasurements c = measure_case(histories(s), thorax(s), s.m, s.v0);
  CaseRun sur;
  sur.name = "A";
  sur.variant = "surhubyx";
  sur.m = c;
  sur.wall = 100.0;
  sur.end_time = 6e-3;
  sur.cycles = 1000;
  sur.elements = 37000;
  sur.particles = 26000;
  sur.dt_first = 0.8e-6;
  CaseRun hub = sur;
  hub.variant = "hubyx";
  hub.wall = 400.0;
  hub.cycles = 2000;
  hub.elements = 36000 + 16000;
  hub.shells = 16000;
  hub.particles = 110000;
  hub.dt_first = 0.4e-6;
  hub.m.force_peak.value = 1.1 * c.force_peak.value;
  CaseRun only_b = sur;
  only_b.name = "B";
  only_b.end_time = 10e-3;
  EXPECT_TRUE(cost_study_markdown({sur, only_b}).empty());
  const std::string md = cost_study_markdown({sur, hub, only_b});
  EXPECT_NE(md.find("| shell elements | 16000 | 0 | 77 800 | 0 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| brick elements | 36000 | 37000 | 36 600 | 37 000 |"), std::string::npos);
  EXPECT_NE(md.find("| SPH particles | 110000 | 26000 | 109 000 | 26 265 |"), std::string::npos);
  EXPECT_NE(md.find("| time, case A (6 ms simulated) | 6 min 40 s | 1 min 40 s | 13 h 00 min | "
                    "10 h 00 min |"),
            std::string::npos) << md;
  // 400 s / 100 s = 4.00 (75 % saved) against the paper's 13 h / 10 h = 1.30 (23 %)
  EXPECT_NE(md.find("| A | 4.00 | 1.30 | 75 % | 23 % | 2000 / 1000 | 0.400 / 0.800 | 200.0 / 100.0 |"),
            std::string::npos) << md;
  EXPECT_EQ(md.find("| B |"), std::string::npos);
  EXPECT_NE(md.find("| +10 % |"), std::string::npos) << md;  // the peak force difference
}

}  // namespace
}  // namespace blunt
