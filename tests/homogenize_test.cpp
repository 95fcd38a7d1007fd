// The homogenisation chain of the SurHUByx paper (issue 3, Sec. 6): Table 1 and Table 2 values
// from the shipped inputs, the equations' identities, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>

#include "engine/error.hpp"
#include "io/homogenize.hpp"

namespace blunt {
namespace {

const std::string kFile = std::string(BLUNT_SOURCE_DIR) + "/scenes/homogenize_surhubyx.toml";

TEST(Homogenize, ReproducesTables1And2) {
  const HomogenizeResult r = homogenize(read_homogenize_file(kFile));
  ASSERT_EQ(r.sections.size(), 2u);
  const SectionResult& bone = r.sections[0];
  const SectionResult& cart = r.sections[1];
  EXPECT_NEAR(bone.e_sub / 1e6, 20226.0, 0.001 * 20226.0);  // Table 1, homogenised bone
  EXPECT_NEAR(cart.e_sub / 1e6, 148.0, 0.001 * 148.0);      // Table 1, homogenised cartilage
  // Eq. 5: the resin beam has the same E I, so the diameter scales as (E_sub / E_resin)^(1/4)
  EXPECT_NEAR(bone.scale, std::pow(bone.e_sub / 2225e6, 0.25), 1e-12);
  EXPECT_NEAR(2225e6 * std::pow(bone.d_resin, 4), bone.e_sub * std::pow(bone.d_sub, 4),
              1e-9 * bone.e_sub * std::pow(bone.d_sub, 4));
  // Eq. 6: the enlarged cartilage keeps its E I; Table 2 gives 16 MPa (two significant digits)
  EXPECT_NEAR(cart.e_resin * std::pow(cart.d_resin, 4), cart.e_sub * std::pow(cart.d_sub, 4),
              1e-9 * cart.e_sub * std::pow(cart.d_sub, 4));
  EXPECT_NEAR(cart.e_resin / 1e6, 16.0, 0.5);
}

// With the homogenised solid on the outer diameter, Eq. 1 is the cortical/trabecular mixture
// E_cor (1 - r^4) + E_tra r^4, which cannot exceed E_cor: Table 1 needs the core diameter.
TEST(Homogenize, OuterDiameterGivesTheMixtureRule) {
  HomogenizeSpec s = read_homogenize_file(kFile);
  s.solid_is_core = false;
  const HomogenizeResult r = homogenize(s);
  const SectionSpec& in = s.sections[0];
  const double r4 = std::pow(in.core_diameter / in.outer_diameter, 4);
  EXPECT_NEAR(r.sections[0].e_sub, in.e_cortical * (1 - r4) + in.e_trabecular * r4, 1e-3);
  EXPECT_LT(r.sections[0].e_sub, in.e_cortical);
}

std::string error_of(const std::string& text) {
  try {
    homogenize(read_homogenize_string(text, "h.toml"));
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for:\n" << text;
  return "";
}

TEST(Homogenize, BadInput) {
  const std::string head = "[homogenize]\nresin_modulus = \"2225 MPa\"\n";
  const std::string bone =
      "[[section]]\nname = \"rib\"\nrole = \"bone\"\ncortical_modulus = \"9374 MPa\"\n"
      "trabecular_modulus = \"1800 MPa\"\nouter_diameter = \"10 mm\"\ncore_diameter = \"7.6 mm\"\n";
  std::string cart = bone;
  cart.replace(cart.find("\"bone\""), 6, "\"cartilage\"");
  EXPECT_NE(error_of(head + cart).find("no bone section"), std::string::npos);
  EXPECT_NE(error_of(head + bone + "colour = 1\n").find("section[0].colour: unknown key"),
            std::string::npos);
  std::string big = bone;
  big.replace(big.find("7.6 mm"), 6, "12 mm");
  EXPECT_NE(error_of(head + big).find("core_diameter"), std::string::npos);
  EXPECT_NE(error_of("[homogenize]\nresin_modulus = 2225\n" + bone).find("needs a unit"),
            std::string::npos);
  EXPECT_NE(error_of(head).find("[[section]]"), std::string::npos);
  std::string wrong = bone;
  wrong.replace(wrong.find("\"10 mm\""), 7, "\"10 MPa\"");
  EXPECT_NE(error_of(head + wrong).find("h.toml:8:"), std::string::npos);
}

TEST(Homogenize, CommandPrintsTheChain) {
  const std::string out = ::testing::TempDir() + "/homog.txt";
  const std::string cmd =
      std::string("'") + BLUNT_EXE + "' homogenize '" + kFile + "' > '" + out + "' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string json = ::testing::TempDir() + "/homog.json";
  const std::string cmd2 =
      std::string("'") + BLUNT_EXE + "' homogenize --json '" + kFile + "' > '" + json + "'";
  ASSERT_EQ(std::system(cmd2.c_str()), 0);
  std::ifstream a(out), b(json);
  std::string ta((std::istreambuf_iterator<char>(a)), {}),
      tb((std::istreambuf_iterator<char>(b)), {});
  EXPECT_NE(ta.find("costal cartilage"), std::string::npos) << ta;
  EXPECT_NE(ta.find("20229.9"), std::string::npos) << ta;
  EXPECT_NE(tb.find("\"bone_scale\": 1.7364"), std::string::npos) << tb;
}

}  // namespace
}  // namespace blunt
