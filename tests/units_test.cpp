// Tests of io/units: quantities with units in scene files (design.md Sec. 7).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "io/units.hpp"

namespace {

using blunt::units::Dim;
using blunt::units::Quantity;

// Parses text, expects success, returns the quantity.
Quantity parse_ok(const std::string& text) {
  Quantity q;
  std::string err;
  EXPECT_TRUE(blunt::units::parse_quantity(text, q, err)) << "'" << text << "': " << err;
  return q;
}

// Parses text, expects failure, returns the reason.
std::string parse_bad(const std::string& text) {
  Quantity q;
  std::string err;
  EXPECT_FALSE(blunt::units::parse_quantity(text, q, err)) << "'" << text << "' was accepted";
  return err;
}

void expect_quantity(const std::string& text, double expected_si, const Dim& dim) {
  const Quantity q = parse_ok(text);
  EXPECT_NEAR(q.value, expected_si, 1e-12 * std::abs(expected_si)) << text;
  EXPECT_EQ(q.dim, dim) << text << ": got L^" << q.dim.l << " M^" << q.dim.m << " T^" << q.dim.t;
}

TEST(Units, Mass) { expect_quantity("140 g", 0.14, blunt::units::kMass); }

TEST(Units, Velocity) { expect_quantity("20 m/s", 20.0, blunt::units::kVelocity); }

TEST(Units, Pressure) { expect_quantity("2225 MPa", 2.225e9, blunt::units::kPressure); }

TEST(Units, DensityWithCaretPower) {
  expect_quantity("7850 kg/m^3", 7850.0, blunt::units::kDensity);
}

TEST(Units, DensityWithTrailingDigitPower) {
  expect_quantity("7850 kg/m3", 7850.0, blunt::units::kDensity);
  // scaled symbols with a power: 7.85 g/cm^3 is 7850 kg/m^3
  expect_quantity("7.85 g/cm^3", 7850.0, blunt::units::kDensity);
}

TEST(Units, RateWithOneOverSecond) { expect_quantity("1.5e-3 1/s", 1.5e-3, blunt::units::kRate); }

TEST(Units, Acceleration) { expect_quantity("9.81 m/s^2", 9.81, Dim{1, 0, -2}); }

TEST(Units, Microseconds) { expect_quantity("10 us", 1e-5, blunt::units::kTime); }

TEST(Units, DampingProduct) {
  // N*s/m = kg/s
  expect_quantity("3 N*s/m", 3.0, Dim{0, 1, -1});
}

TEST(Units, NegativePowerAndDotSeparator) {
  expect_quantity("9.81 m.s^-2", 9.81, Dim{1, 0, -2});
  expect_quantity("-20 mm/ms", -20.0, blunt::units::kVelocity);
}

TEST(Units, BareNumberIsDimensionless) {
  expect_quantity("0.3", 0.3, blunt::units::kDimensionless);
}

TEST(Units, RejectsUnknownUnit) {
  const std::string err = parse_bad("12 furlongs");
  EXPECT_NE(err.find("unknown unit"), std::string::npos) << err;
  EXPECT_NE(err.find("furlongs"), std::string::npos) << err;
}

TEST(Units, RejectsText) {
  const std::string err = parse_bad("abc");
  EXPECT_NE(err.find("number"), std::string::npos) << err;
}

TEST(Units, RejectsBadPower) {
  const std::string err = parse_bad("1 m^x");
  EXPECT_NE(err.find("power"), std::string::npos) << err;
}

TEST(Units, RejectsMalformedUnits) {
  parse_bad("1 m//s");
  parse_bad("1 m/");
  parse_bad("");
}

TEST(Units, ParseUnitScaleAndDim) {
  double scale = 0.0;
  Dim dim;
  std::string err;
  ASSERT_TRUE(blunt::units::parse_unit("kN", scale, dim, err)) << err;
  EXPECT_DOUBLE_EQ(scale, 1e3);
  EXPECT_EQ(dim, blunt::units::kForce);
  ASSERT_TRUE(blunt::units::parse_unit("mm", scale, dim, err)) << err;
  EXPECT_DOUBLE_EQ(scale, 1e-3);
  EXPECT_EQ(dim, blunt::units::kLength);
  EXPECT_FALSE(blunt::units::parse_unit("furlong", scale, dim, err));
}

TEST(Units, SiNames) {
  EXPECT_EQ(blunt::units::si_name(blunt::units::kPressure), "Pa");
  EXPECT_EQ(blunt::units::si_name(blunt::units::kVelocity), "m/s");
  EXPECT_EQ(blunt::units::si_name(blunt::units::kDensity), "kg/m^3");
}

TEST(Units, SystemScaleSI) {
  double s = 0.0;
  ASSERT_TRUE(blunt::units::system_scale("SI", blunt::units::kPressure, s));
  EXPECT_DOUBLE_EQ(s, 1.0);
  ASSERT_TRUE(blunt::units::system_scale("SI", blunt::units::kDensity, s));
  EXPECT_DOUBLE_EQ(s, 1.0);
  ASSERT_TRUE(blunt::units::system_scale("SI", blunt::units::kTime, s));
  EXPECT_DOUBLE_EQ(s, 1.0);
}

TEST(Units, SystemScaleMmMsKg) {
  double s = 0.0;
  // pressure in mm-ms-kg is kg/(mm ms^2) = 1e9 Pa (GPa)
  ASSERT_TRUE(blunt::units::system_scale("mm-ms-kg", blunt::units::kPressure, s));
  EXPECT_NEAR(s, 1e9, 1e-3);
  // velocity mm/ms = m/s
  ASSERT_TRUE(blunt::units::system_scale("mm-ms-kg", blunt::units::kVelocity, s));
  EXPECT_NEAR(s, 1.0, 1e-15);
  // density kg/mm^3 = 1e9 kg/m^3
  ASSERT_TRUE(blunt::units::system_scale("mm-ms-kg", blunt::units::kDensity, s));
  EXPECT_NEAR(s, 1e9, 1e-3);
  // force kg mm/ms^2 = kN
  ASSERT_TRUE(blunt::units::system_scale("mm-ms-kg", blunt::units::kForce, s));
  EXPECT_NEAR(s, 1e3, 1e-9);
  ASSERT_TRUE(blunt::units::system_scale("mm-ms-kg", blunt::units::kLength, s));
  EXPECT_DOUBLE_EQ(s, 1e-3);
  ASSERT_TRUE(blunt::units::system_scale("mm-ms-kg", blunt::units::kTime, s));
  EXPECT_DOUBLE_EQ(s, 1e-3);
}

TEST(Units, SystemScaleMmSTonne) {
  double s = 0.0;
  // mm-s-t: pressure is t/(mm s^2) = 1e6 Pa (MPa)
  ASSERT_TRUE(blunt::units::system_scale("mm-s-t", blunt::units::kPressure, s));
  EXPECT_NEAR(s, 1e6, 1e-6);
}

TEST(Units, SystemScaleUnknown) {
  double s = 0.0;
  EXPECT_FALSE(blunt::units::system_scale("imperial", blunt::units::kLength, s));
}

}  // namespace
