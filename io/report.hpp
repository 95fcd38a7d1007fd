// io/report.hpp -- the validation report of `blunt validate` (issue 8): the Bir cases run on the
// thorax model, in Markdown with the PNG plots of each case, tables of the peaks and VCmax, the
// energy balance, element and particle counts, cycles, wall time and cost per pass, and the
// comparison with the CPU times of the SurHUByx paper (Chaufer et al. 2023, Table 4).
#pragma once

#include <string>
#include <vector>

#include "engine/executor.hpp"
#include "engine/solver.hpp"
#include "io/bir_case.hpp"

namespace blunt {

// What the report needs of one case's run.
struct CaseRun {
  std::string name;       // "A", "B", "C"
  std::string scene;      // the scene file
  std::string dir;        // its output directory, relative to the report
  std::string variant;    // "surhubyx" or "hubyx"
  std::string resolution;
  CaseMeasurements m;
  std::vector<std::string> plots;  // PNG files, relative to the report
  std::int64_t cycles = 0;
  double end_time = 0.0;  // s, simulated
  double wall = 0.0;      // s
  double dt_first = 0.0, dt_last = 0.0;  // s
  std::string dt_part;                    // what set the first stable step
  std::vector<PassStat> passes;
  EnergyBalance energy;
  std::vector<PartEnergy> parts;  // the element energies by part at the end
  std::size_t elements = 0, particles = 0, nodes = 0;
  std::size_t shells = 0;  // of the elements
  int threads = 1;
  bool failed = false;
  std::string failure;
};

struct ReportInfo {
  std::string title = "blunt validation: the Bir et al. 2004 cases";
  std::string version, git_rev, machine, date;
  std::string corridors;  // the corridor directory given, or empty
};

// The wall time of the SPH passes (those named sph.*), s.
double sph_pass_seconds(const std::vector<PassStat>& passes);

// The SurHUByx paper's CPU time of a case (Table 4, Radioss, machine and cores not stated), s;
// variant "surhubyx" or "hubyx"; 0 for an unknown case.
double paper_cpu_seconds(const std::string& case_name, const std::string& variant);

// The simulated time of a case in the paper (6, 10, 8 ms), s; 0 for an unknown case.
double paper_end_time(const std::string& case_name);

// The cost study of issue 9 (the paper's Table 4 on blunt's two thorax variants): for every case
// run on both variants over its whole simulated time, the wall times and their ratio
// hubyx / surhubyx against the paper's, and the response difference; empty without such a pair.
std::string cost_study_markdown(const std::vector<CaseRun>& runs);

std::string validation_report(const std::vector<CaseRun>& runs, const ReportInfo& info);

}  // namespace blunt
