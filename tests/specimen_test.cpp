// The material library and the characterisation drivers (scenes/specimen.hpp): uniaxial tension
// and compression against the closed forms, the Johnson-Cook rate effect and failure, the
// visco-hyperelastic gel against its hereditary integral, three-point bending against beam
// theory and the homogenised bone against its resin equivalent (Chaufer et al. 2023, Eq. 5).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include "engine/error.hpp"
#include "io/materials.hpp"
#include "io/scene_reader.hpp"
#include "scenes/specimen.hpp"
#include "test_util.hpp"

namespace blunt {
namespace {

namespace fs = std::filesystem;

const MaterialSpec& lib(const std::string& name) { return test::library_material(name); }

// Largest relative deviation from the closed form over the points with from <= |eng strain| <= to.
double worst_deviation(const SpecimenResult& r, double from, double to = 1e30) {
  double worst = 0.0;
  for (const SpecimenPoint& p : r.points)
    if (std::abs(p.eng_strain) >= from && std::abs(p.eng_strain) <= to &&
        !std::isnan(p.closed_form))
      worst = std::max(worst, std::abs(p.true_stress - p.closed_form) / std::abs(p.closed_form));
  return worst;
}

TEST(MaterialLibrary, EveryEntryReadsAndCitesItsSource) {
  const std::vector<MaterialSpec> all = read_material_library(default_material_library());
  ASSERT_GE(all.size(), 9u);
  for (const char* name : {"resin_bone", "elastomer_cartilage", "sebs_mediastinum",
                           "sebs_organ_gel", "sebs_muscle", "vinyl_skin", "cortical_bone",
                           "trabecular_bone", "hubyx_cartilage"})
    EXPECT_NO_THROW(lib(name)) << name;
  for (const MaterialSpec& m : all) {
    EXPECT_NE(m.source.find("Chaufer"), std::string::npos) << m.name << ": no source";
    if (!m.assumption.empty()) {
      EXPECT_NE(m.assumption.find("assumption"), std::string::npos) << m.name;
    }
  }
  // the values the paper gives (surhubyx.md, Table 2)
  const auto& skin = std::get<OgdenParams>(lib("vinyl_skin").params);
  EXPECT_NEAR(skin.shear_modulus(), 0.902e6, 0.001e6);
  EXPECT_DOUBLE_EQ(lib("resin_bone").young, 2225e6);
  EXPECT_DOUBLE_EQ(std::get<JohnsonCookParams>(lib("resin_bone").params).eps_fail, 0.03);
  // the gel's values are not in the paper: they must be labelled as assumed
  EXPECT_FALSE(lib("sebs_organ_gel").assumption.empty());
  EXPECT_EQ(std::get<ViscoOgdenParams>(lib("sebs_organ_gel").params).prony.terms, 2);
}

const char* kLibScene = R"([scene]
title = "library reference"
[run]
end_time = "1 us"
[materials.skin]
library = "vinyl_skin"
density = "1100 kg/m^3"
[parts.block]
material = "skin"
block = { size = ["10 mm", "10 mm", "10 mm"], divisions = [1, 1, 1] }
)";

TEST(MaterialLibrary, SceneRefersByNameAndOverrides) {
  const SceneSpec s = read_scene_string(kLibScene, "lib.toml");
  ASSERT_EQ(s.materials.size(), 1u);
  const MaterialSpec& m = s.materials[0];
  EXPECT_EQ(m.library, "vinyl_skin");
  EXPECT_EQ(m.model, "ogden");
  EXPECT_DOUBLE_EQ(m.density, 1100.0);  // overridden
  EXPECT_DOUBLE_EQ(std::get<OgdenParams>(m.params).mu[0], 0.318e6);  // from the library
  EXPECT_NO_THROW(build_scene(s));
}

std::string error_of(const std::string& text) {
  try {
    read_scene_string(text, "lib.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(MaterialLibrary, UnknownEntryAndUnknownOverrideNameTheSceneLine) {
  const std::string bad_entry = test::with(kLibScene, "\"vinyl_skin\"", "\"vinyl_skn\"");
  const std::string e1 = error_of(bad_entry);
  EXPECT_EQ(e1.rfind("lib.toml:" + std::to_string(test::line_of(bad_entry, "vinyl_skn")), 0), 0u)
      << e1;
  EXPECT_NE(e1.find("vinyl_skin"), std::string::npos) << "no list of known entries: " << e1;
  const std::string bad_key = test::with(kLibScene, "density = \"1100 kg/m^3\"", "densty = 3");
  const std::string e2 = error_of(bad_key);
  EXPECT_EQ(e2.rfind("lib.toml:" + std::to_string(test::line_of(bad_key, "densty")), 0), 0u)
      << e2;
  EXPECT_NE(e2.find("unknown key"), std::string::npos) << e2;
}

TEST(MaterialLibrary, BadLibraryValueNamesTheLibraryFile) {
  const fs::path dir = fs::temp_directory_path() / ("blunt_lib_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  {
    std::ofstream(dir / "mylib.toml") << "[gel]\nmodel = \"ogden\"\ndensity = \"1000 kg/m^3\"\n"
                                         "poisson_ratio = 0.49\nmu = [\"10 kPa\"]\n"
                                         "alpha = [-2.0]\n";
    std::ofstream(dir / "scene.toml")
        << test::with(test::with(kLibScene, "\"vinyl_skin\"", "\"gel\""), "[scene]\n",
                      "[scene]\nmaterial_library = \"mylib.toml\"\n");
  }
  std::string msg;
  try {
    read_scene_file((dir / "scene.toml").string());
  } catch (const InputError& e) {
    msg = e.what();
  }
  fs::remove_all(dir);
  // mu and alpha of opposite signs: unstable, reported at the library's line 5
  EXPECT_NE(msg.find("mylib.toml:5:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("same sign"), std::string::npos) << msg;
}

// Ogden (vinyl skin): uniaxial tension to a stretch of 2 and compression to 0.5, within 1 % of
// the incompressible closed form (nu = 0.499).
TEST(Specimen, OgdenTensionAndCompressionFollowTheClosedForm) {
  const MaterialParams& skin = lib("vinyl_skin").params;
  UniaxialTest t;
  t.rate = 20.0;
  t.strain = 1.0;
  const SpecimenResult ten = run_uniaxial(skin, t);
  ASSERT_FALSE(ten.failed) << ten.failure;
  EXPECT_NEAR(ten.points.back().eng_strain, 1.0, 1e-3);
  EXPECT_LT(worst_deviation(ten, 0.1), 0.01);
  t.tension = false;
  t.strain = 0.5;
  const SpecimenResult com = run_uniaxial(skin, t);
  ASSERT_FALSE(com.failed) << com.failure;
  EXPECT_NEAR(com.points.back().eng_strain, -0.5, 1e-3);
  EXPECT_LT(worst_deviation(com, 0.1), 0.01);
}

// Johnson-Cook resin: quasi-static tension follows E (eps - eps_p) = sig_y to 0.5 % up to the
// failure strain, where every element erodes; at 20 /s the flow stress rises by the rate term.
TEST(Specimen, JohnsonCookResinRateEffectAndFailure) {
  const MaterialParams& resin = lib("resin_bone").params;
  const auto& jc = std::get<JohnsonCookParams>(resin);
  UniaxialTest t;
  t.rate = 0.02;
  t.strain = 0.06;
  const SpecimenResult slow = run_uniaxial(resin, t);
  EXPECT_TRUE(slow.broken);
  EXPECT_GT(slow.mass_scale, 1.0);
  EXPECT_LT(slow.max_kinetic_ratio, 1e-3);
  EXPECT_LT(worst_deviation(slow, 0.001), 0.005);
  // broken at the failure plastic strain: true strain eps_fail + sig / E
  const double e_break = slow.points.back().true_strain;
  EXPECT_NEAR(e_break, jc.eps_fail + slow.points.back().true_stress / lib("resin_bone").young,
              0.002);
  t.rate = 20.0;
  const SpecimenResult fast = run_uniaxial(resin, t);
  // dynamic: stress waves along the specimen; erosion starts where they peak, before eps_fail
  EXPECT_LT(worst_deviation(fast, 0.012, 0.035), 0.03);
  auto at = [](const SpecimenResult& r, double eps, bool closed) {
    for (std::size_t i = 1; i < r.points.size(); ++i)
      if (r.points[i].true_strain >= eps)
        return closed ? r.points[i].closed_form : r.points[i].true_stress;
    return 0.0;
  };
  // the rate term: 1 + C ln(20 / 0.02) = 1.35 on the yield stress; at equal total strain the
  // closed forms give the ratio with the hardening of each curve's own plastic strain
  const double expect = at(fast, 0.03, true) / at(slow, 0.03, true);
  EXPECT_GT(expect, 1.25);
  EXPECT_NEAR(at(fast, 0.03, false) / at(slow, 0.03, false), expect, 0.02);
}

// The organ gel (visco-hyperelastic Ogden): compression at both rates against the hereditary
// integral of the incompressible Ogden curve; the fast test is stiffer.
TEST(Specimen, ViscoOgdenGelFollowsTheHereditaryIntegral) {
  const MaterialParams& gel = lib("sebs_organ_gel").params;
  UniaxialTest t;
  t.tension = false;
  t.strain = 0.4;
  t.rate = 20.0;
  const SpecimenResult fast = run_uniaxial(gel, t);
  t.rate = 0.02;
  const SpecimenResult slow = run_uniaxial(gel, t);
  // 20 /s is a dynamic test for this gel (a bar wave takes 1.2 ms along the specimen, the test
  // 20 ms): the stress carries wave noise of a few %
  EXPECT_LT(worst_deviation(fast, 0.15), 0.04);
  EXPECT_LT(worst_deviation(slow, 0.1), 0.01);
  EXPECT_GT(fast.points.back().true_stress / slow.points.back().true_stress, 1.4);
}

// Linear elastic cartilage: E ln(L / L0) to 0.1 %.
TEST(Specimen, ElasticFollowsTheHypoelasticClosedForm) {
  UniaxialTest t;
  t.rate = 0.02;
  t.strain = 0.05;
  const SpecimenResult r = run_uniaxial(lib("elastomer_cartilage").params, t);
  EXPECT_LT(worst_deviation(r, 0.005), 0.001);
}

// Three-point bending of the homogenised bone beam and of its resin equivalent with the diameter
// of Eq. 5, D_resin = D (E_sub / E_resin)^(1/4): the same F/delta within 3 %, each within 10 %
// of 48 E I / L^3 on this coarse mesh (6 elements across; finer meshes converge, bench/README.md).
TEST(Bending, HomogenisedBoneAndResinEquivalentHaveTheSameStiffness) {
  const MaterialSpec& bone = lib("homogenised_bone");
  const MaterialSpec& resin = lib("resin_bone");
  BendingTest t;
  t.diameter = 7.5e-3;
  t.span = 90e-3;
  const BendingResult b = run_three_point_bending(bone.params, t);
  t.diameter *= std::pow(bone.young / resin.young, 0.25);
  const BendingResult r = run_three_point_bending(resin.params, t);
  EXPECT_NEAR(b.euler_bernoulli / r.euler_bernoulli, 1.0, 1e-12);  // Eq. 5 holds exactly
  EXPECT_NEAR(r.stiffness / b.stiffness, 1.0, 0.03);
  EXPECT_NEAR(b.stiffness / b.euler_bernoulli, 1.0, 0.10);
  EXPECT_NEAR(r.stiffness / r.euler_bernoulli, 1.0, 0.10);
}

// The homogenisation checked end to end (Chaufer et al. 2023, Sec. 2.1-2.2): three-point bending
// of a rib of HUByx's section, a cortical shell (Table 1: E_cor 9374 MPa) glued on a trabecular
// brick core (E_tra 1800 MPa), of its homogenised solid on the core diameter (Eq. 1, D_sub = d,
// io/homogenize.hpp) and of its resin equivalent (Table 2: 2225 MPa) with Eq. 5's diameter:
// the same F/delta within 5 %, each within 10 % of 48 E I / L^3.
// The rib: scenes/homogenize_surhubyx.toml's, core d = 7.62 mm inside D = 10 mm, so a cortical
// thickness t = (D - d) / 2 = 1.19 mm. The shell is modelled on the core's surface
// (scenes/specimen.hpp), so Eq. 1 is taken for that section: Eq. 3's I_cor becomes the annulus
// d - t .. d + t, Eq. 2's I_tra and I_sub (Eq. 1's D_sub = d) stay pi d^4 / 64 (written out here:
// io/homogenize.hpp's homogenize() takes Eq. 3's annulus d .. D). E_sub is then 13.8 GPa, not
// Table 1's 20.2 GPa (which has the cortex outside the core, up to D). Without the shell the core
// alone is 7.7 times softer than (b); on the other test's mesh (span 90 mm) (b) is 12 % stiffer.
// Mesh: 16 faces around (core_cells 4, ring_cells 1: flat one-point facets 4 % short of the
// tube's I; the 8 of the other test's mesh make an octagon 17 % short), the same hourglass
// stiffness 0.05 for hexahedra and shells, loading over 2.5 periods of the first mode (F/delta
// within 0.1 % of 10 periods'). The composite's shear flexibility is larger than its
// homogenised solid's (Eq. 1 keeps E I only): 2.7 % against 1.0 % of the deflection at this span.
TEST(Bending, CorticalShellOnTrabecularCoreMatchesItsHomogenisedSolidAndResin) {
  const MaterialSpec& cor = lib("cortical_bone");
  const MaterialSpec& tra = lib("trabecular_bone");
  const MaterialSpec& hom = lib("homogenised_bone");
  const MaterialSpec& resin = lib("resin_bone");
  const double d = 7.62e-3, t_cor = 0.5 * (10e-3 - d);
  constexpr double pi = std::numbers::pi;
  const double i_tra = pi * std::pow(d, 4) / 64.0;                                     // Eq. 2
  const double i_cor = pi * (std::pow(d + t_cor, 4) - std::pow(d - t_cor, 4)) / 64.0;  // Eq. 3
  const double i_sub = i_tra;                                            // Eq. 1 with D_sub = d
  const double e_sub = (cor.young * i_cor + tra.young * i_tra) / i_sub;  // Eq. 1
  EXPECT_NEAR(e_sub / 13.8e9, 1.0, 0.01);

  BendingTest t;
  t.diameter = d;
  t.span = 110e-3;
  t.core_cells = 4;
  t.ring_cells = 1;
  t.periods = 2.5;
  t.hourglass = {0.0, 0.05};
  t.cortical = cor.params;
  t.cortical_thickness = t_cor;
  const BendingResult a = run_three_point_bending(tra.params, t);  // (a) shell + core
  EXPECT_GT(a.shells, 0u);
  EXPECT_NEAR(a.euler_bernoulli * std::pow(t.span, 3) / (48.0 * e_sub * i_sub), 1.0, 1e-12);

  // (b) the homogenised solid: the library's homogenised bone with Eq. 1's modulus
  auto solid = std::get<JohnsonCookParams>(hom.params);
  solid.bulk *= e_sub / hom.young;
  solid.shear *= e_sub / hom.young;
  t.cortical.reset();
  const BendingResult b = run_three_point_bending(solid, t);
  EXPECT_NEAR(b.young / e_sub, 1.0, 1e-12);
  EXPECT_NEAR(b.euler_bernoulli / a.euler_bernoulli, 1.0, 1e-12);

  // (c) the resin equivalent, Eq. 5: D_resin = d (E_sub / E_resin)^(1/4)
  t.diameter = d * std::pow(e_sub / resin.young, 0.25);
  const BendingResult c = run_three_point_bending(resin.params, t);
  EXPECT_NEAR(c.euler_bernoulli / a.euler_bernoulli, 1.0, 1e-12);

  EXPECT_NEAR(b.stiffness / a.stiffness, 1.0, 0.05);
  EXPECT_NEAR(c.stiffness / a.stiffness, 1.0, 0.05);
  EXPECT_NEAR(c.stiffness / b.stiffness, 1.0, 0.05);
  for (const BendingResult* r : {&a, &b, &c})
    EXPECT_NEAR(r->stiffness / r->euler_bernoulli, 1.0, 0.10);
  std::printf("F/delta: shell+core %.4g, homogenised %.4g, resin %.4g N/m (48EI/L^3 %.4g)\n",
              a.stiffness, b.stiffness, c.stiffness, a.euler_bernoulli);
}

}  // namespace
}  // namespace blunt
