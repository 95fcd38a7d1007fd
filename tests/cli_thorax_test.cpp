// The command-line tool on the thorax model: `run` of an impact (measurements and plots),
// `--set` overrides, `render`, `anthropometry` and `validate` (issues 7 and 8). Runs the built
// `blunt` executable (BLUNT_EXE) on the coarse thorax, with short end times.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "test_util.hpp"

namespace {

namespace fs = std::filesystem;
using blunt::test::CommandResult;
using blunt::test::read_file;

const std::string kScene = std::string(BLUNT_SOURCE_DIR) + "/scenes/thorax_coarse_impact.toml";

class CliThorax : public ::testing::Test {
 protected:
  CommandResult blunt(const std::string& args) const {
    return blunt::test::run_in(dir_.path(), BLUNT_EXE, args);
  }
  // `blunt validate ARGS -q -t 2 -o val` on the coarse model: its report ("" when it failed)
  std::string validate(const std::string& args) const {
    const CommandResult r = blunt("validate " + args + " --resolution coarse -q -t 2 -o val");
    EXPECT_EQ(r.rc, 0) << r.output;
    return r.rc == 0 ? read_file(dir_.path() / "val" / "report.md") : std::string();
  }
  blunt::test::TempDir tmp_{"blunt_cli_thorax"};
  const blunt::test::TempDir& dir_ = tmp_;
};

bool have_matplotlib() { return std::system("/usr/bin/python3 -c 'import matplotlib' 2>/dev/null") == 0; }

TEST_F(CliThorax, RunWritesMeasurementsAndPlots) {
  const fs::path out = dir_.path() / "impact";
  const CommandResult r = blunt("run '" + kScene + "' -q -t 2 --set 'run.end_time=\"0.1 ms\"' -o '" +
                         out.string() + "'");
  ASSERT_EQ(r.rc, 0) << r.output;
  ASSERT_TRUE(fs::exists(out / "measurements.csv")) << r.output;
  ASSERT_TRUE(fs::exists(out / "measurements.md"));
  const std::string md = read_file(out / "measurements.md");
  EXPECT_NE(md.find("Bir 2004 case A"), std::string::npos) << md;
  EXPECT_NE(md.find("corridor data not supplied"), std::string::npos) << md;
  // the override is recorded with the scene
  EXPECT_NE(read_file(out / "scene.toml").find("# --set run.end_time"), std::string::npos);
  EXPECT_NE(read_file(out / "summary.txt").find("completed"), std::string::npos);
  if (have_matplotlib()) {
    for (const char* f : {"measurements_force.png", "measurements_deflection.png", "measurements_vc.png"})
      EXPECT_TRUE(fs::exists(out / f)) << f << "\n" << r.output;
  }
}

TEST_F(CliThorax, BadOverrideExits2) {
  const CommandResult r = blunt("run '" + kScene + "' -q --set 'thorax.resolution=\"huge\"' -o x");
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_NE(r.output.find("huge"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_.path() / "x"));
  const CommandResult r2 = blunt("run '" + kScene + "' -q --set novalue -o x");
  EXPECT_EQ(r2.rc, 2) << r2.output;
  EXPECT_NE(r2.output.find("key=value"), std::string::npos) << r2.output;
}

TEST_F(CliThorax, RenderAndAnthropometry) {
  const CommandResult r = blunt("render '" + kScene + "' --size 400 -o views");
  ASSERT_EQ(r.rc, 0) << r.output;
  for (const char* f : {"front.png", "side.png", "cut_sagittal.png", "cut_transverse.png", "front_inner.png"})
    EXPECT_TRUE(fs::exists(dir_.path() / "views" / f)) << f;
  const CommandResult a =
      blunt("anthropometry '" + std::string(BLUNT_SOURCE_DIR) + "/scenes/bir_case_a.toml'");
  EXPECT_EQ(a.rc, 0) << a.output;
  EXPECT_NE(a.output.find("left lung height"), std::string::npos) << a.output;
  EXPECT_NE(a.output.find("all within range"), std::string::npos) << a.output;
}

TEST_F(CliThorax, ValidateWritesAReport) {
  const std::string report = validate("--cases a,c --end-time '0.05 ms'");
  EXPECT_NE(report.find("## Case A"), std::string::npos) << report;
  EXPECT_NE(report.find("## Case C"), std::string::npos) << report;
  EXPECT_NE(report.find("Corridor data not supplied"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir_.path() / "val" / "case_a" / "measurements.csv"));
  EXPECT_TRUE(fs::exists(dir_.path() / "val" / "case_c" / "measurements.csv"));
  EXPECT_EQ(blunt("validate --cases d").rc, 2);
}

// The hubyx variant's shell parts have no hex groups (the mass sum once indexed them).
TEST_F(CliThorax, AnthropometryOfTheHubyxVariant) {
  std::string scene = read_file(kScene);
  scene.replace(scene.find("[thorax]\n"), 9, "[thorax]\nvariant = \"hubyx\"\n");
  const fs::path path = dir_.path() / "hubyx_coarse.toml";
  {
    std::ofstream out(path);
    out << scene;
  }
  const CommandResult r = blunt("anthropometry '" + path.string() + "'");
  EXPECT_NE(r.output.find("variant hubyx"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("rib-cage height 242.0 mm"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("total mass"), std::string::npos) << r.output;
}

// --variant (issue 9 Sec. 2): both variants of a case, each named in the report; an unknown
// variant is a clear error before anything runs.
TEST_F(CliThorax, ValidateBothVariants) {
  const CommandResult bad = blunt("validate --variant bogus -q -o badval");
  EXPECT_EQ(bad.rc, 2) << bad.output;
  EXPECT_NE(bad.output.find("unknown variant 'bogus' (surhubyx, hubyx or both)"),
            std::string::npos)
      << bad.output;
  EXPECT_FALSE(fs::exists(dir_.path() / "badval" / "report.md"));
  const std::string report = validate("--variant both --cases c --end-time '0.01 ms'");
  EXPECT_NE(report.find("## Case C (surhubyx thorax)"), std::string::npos) << report;
  EXPECT_NE(report.find("## Case C (hubyx thorax)"), std::string::npos) << report;
  EXPECT_NE(report.find("| C | hubyx |"), std::string::npos) << report;  // the cost table
  EXPECT_TRUE(fs::exists(dir_.path() / "val" / "case_c" / "measurements.csv"));
  EXPECT_TRUE(fs::exists(dir_.path() / "val" / "case_c_hubyx" / "measurements.csv"));
}

}  // namespace
