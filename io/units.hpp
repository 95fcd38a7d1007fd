// io/units.hpp -- physical quantities with units in scene files (design.md Sec. 7).
//
// A quantity is written "<number> <unit>", e.g. "140 g", "20 m/s", "2225 MPa", "7850 kg/m^3",
// "1.5e-3 1/s". Units are products and quotients of symbols with optional integer powers
// ("kg/m^3", "kg/m3", "N*s/m", "m.s^-2"). Inside the solver everything is SI (m, kg, s).
#pragma once

#include <string>
#include <string_view>

namespace blunt::units {

// Dimension as exponents of length, mass, time and temperature.
struct Dim {
  int l = 0, m = 0, t = 0, k = 0;  // length, mass, time, temperature
  bool operator==(const Dim&) const = default;
};

inline constexpr Dim kDimensionless{0, 0, 0};
inline constexpr Dim kLength{1, 0, 0};
inline constexpr Dim kMass{0, 1, 0};
inline constexpr Dim kTime{0, 0, 1};
inline constexpr Dim kVelocity{1, 0, -1};
inline constexpr Dim kRate{0, 0, -1};
inline constexpr Dim kDensity{-3, 1, 0};
inline constexpr Dim kPressure{-1, 1, -2};
inline constexpr Dim kForce{1, 1, -2};
inline constexpr Dim kEnergy{2, 1, -2};
inline constexpr Dim kTemperature{0, 0, 0, 1};
inline constexpr Dim kSpecificHeat{2, 0, -2, -1};  // J/(kg K)

// The SI unit of a dimension, e.g. "Pa", "m/s", "kg/m^3".
std::string si_name(const Dim& d);

struct Quantity {
  double value = 0.0;  // in SI
  Dim dim;
};

// Parses a unit expression; returns false with a reason in err.
bool parse_unit(std::string_view text, double& scale, Dim& dim, std::string& err);
// Parses "<number> <unit>" (a bare number is dimensionless); returns false with a reason.
bool parse_quantity(std::string_view text, Quantity& q, std::string& err);

// A named system for bare numbers in a scene ([scene] units = "SI" | "mm-ms-kg" | "mm-s-t"):
// the SI value of 1 in that system for dimension d. Returns false for an unknown system.
bool system_scale(std::string_view system, const Dim& d, double& scale);

}  // namespace blunt::units
