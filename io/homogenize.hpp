// io/homogenize.hpp -- the SurHUByx homogenisation chain (Chaufer et al. 2023, Sec. 2.1-2.2,
// Eqs. 1-6; ../shared/reference/surhubyx.md), as the `blunt homogenize` command.
//
// For a circular section of a cortical shell (modulus E_cor, outer diameter D) around a
// trabecular core (E_tra, diameter d), bending stiffness is kept (three-point bending):
//   (1) E_sub = (E_cor I_cor + E_tra I_tra) / I_sub,  I_cor = pi (D^4 - d^4) / 64 (Eq. 3),
//       I_tra = pi d^4 / 64 (Eq. 2), I_sub = pi D_sub^4 / 64 with D_sub the diameter of the
//       homogenised solid;
//   (4-5) a resin of modulus E_resin with the same E I: D_resin = (64 E_sub I_sub / (pi
//   E_resin))^(1/4),
//       i.e. the diameter scale s = D_resin / D_sub = (E_sub / E_resin)^(1/4);
//   (6) the cartilage enlarged with the bone (same scale s, being continuous with it) keeps its
//       E I with E_cart_resin = E_cart_sub I_cart_sub / I_cart_resin = E_cart_sub / s^4.
// Which D_sub reproduces the paper: Table 1's homogenised bone (20 226 MPa) exceeds the cortical
// modulus (9 374 MPa), so D_sub cannot be the outer diameter D; it is the core diameter d (the
// homogenised solid replaces HUByx's brick core, the shell's stiffness folded into it), with
// d / D = 0.7620 for the bone and 0.7624 for the cartilage (50 MPa -> 148 MPa). Then s = 1.736
// and the cartilage resin modulus is 16.3 MPa, Table 2's 16 MPa. `homogenised_diameter = "outer"`
// selects D_sub = D instead.
#pragma once

#include <string>
#include <vector>

namespace blunt {

struct SectionSpec {
  std::string name;
  std::string role;             // "bone" or "cartilage"
  double e_cortical = 0.0;      // Pa
  double e_trabecular = 0.0;    // Pa
  double outer_diameter = 0.0;  // D, m
  double core_diameter = 0.0;   // d, m
  int line = 0;
};

struct HomogenizeSpec {
  std::string file;
  double e_resin = 0.0;       // Pa
  bool solid_is_core = true;  // D_sub = d (true) or D (false)
  std::vector<SectionSpec> sections;
};

struct SectionResult {
  SectionSpec in;
  double d_sub = 0.0;    // m
  double i_sub = 0.0;    // m^4
  double e_sub = 0.0;    // Pa, Eq. 1
  double d_resin = 0.0;  // m (bone: Eq. 5; cartilage: enlarged by the bone scale)
  double scale = 0.0;    // D_resin / D_sub
  double e_resin = 0.0;  // Pa (bone: the resin; cartilage: Eq. 6)
};

struct HomogenizeResult {
  std::vector<SectionResult> sections;
  double bone_scale = 0.0;  // the diameter scale of the (first) bone section
};

HomogenizeSpec read_homogenize_file(const std::string& path);
HomogenizeSpec read_homogenize_string(const std::string& text, const std::string& name);
// Throws InputError when a cartilage section comes without a bone section to scale it by.
HomogenizeResult homogenize(const HomogenizeSpec& spec);
std::string homogenize_table(const HomogenizeResult& r);
std::string homogenize_json(const HomogenizeResult& r);

}  // namespace blunt
