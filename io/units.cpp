#include "io/units.hpp"

#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>

namespace blunt::units {

namespace {

struct UnitDef {
  std::string_view symbol;
  double scale;
  Dim dim;
};

// Symbols accepted in scene files, with their SI value.
constexpr std::array<UnitDef, 39> kUnits{{
    {"m", 1.0, kLength},         {"mm", 1e-3, kLength},
    {"cm", 1e-2, kLength},       {"um", 1e-6, kLength},
    {"µm", 1e-6, kLength},       {"km", 1e3, kLength},
    {"kg", 1.0, kMass},          {"g", 1e-3, kMass},
    {"mg", 1e-6, kMass},         {"t", 1e3, kMass},
    {"s", 1.0, kTime},           {"ms", 1e-3, kTime},
    {"us", 1e-6, kTime},         {"µs", 1e-6, kTime},
    {"ns", 1e-9, kTime},         {"min", 60.0, kTime},
    {"h", 3600.0, kTime},        {"N", 1.0, kForce},
    {"kN", 1e3, kForce},         {"MN", 1e6, kForce},
    {"mN", 1e-3, kForce},        {"Pa", 1.0, kPressure},
    {"kPa", 1e3, kPressure},     {"MPa", 1e6, kPressure},
    {"GPa", 1e9, kPressure},     {"bar", 1e5, kPressure},
    {"J", 1.0, kEnergy},         {"kJ", 1e3, kEnergy},
    {"mJ", 1e-3, kEnergy},       {"W", 1.0, Dim{2, 1, -3}},
    {"Hz", 1.0, kRate},          {"kHz", 1e3, kRate},
    {"L", 1e-3, Dim{3, 0, 0}},   {"rad", 1.0, kDimensionless},
    {"1", 1.0, kDimensionless},  {"-", 1.0, kDimensionless},
    {"%", 1e-2, kDimensionless}, {"kph", 1.0 / 3.6, kVelocity},
    {"K", 1.0, kTemperature},
}};

const UnitDef* find_unit(std::string_view s) {
  for (const auto& u : kUnits)
    if (u.symbol == s) return &u;
  return nullptr;
}

Dim scaled(const Dim& d, int p) { return {d.l * p, d.m * p, d.t * p, d.k * p}; }
Dim added(const Dim& a, const Dim& b) { return {a.l + b.l, a.m + b.m, a.t + b.t, a.k + b.k}; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// One factor: symbol with an optional power ("m^3", "m3", "s^-2", "s-2").
bool parse_factor(std::string_view f, double& scale, Dim& dim, std::string& err) {
  std::string_view sym = f;
  int power = 1;
  const auto caret = f.find('^');
  if (caret != std::string_view::npos) {
    sym = f.substr(0, caret);
    const std::string_view p = f.substr(caret + 1);
    const auto r = std::from_chars(p.data(), p.data() + p.size(), power);
    if (r.ec != std::errc() || r.ptr != p.data() + p.size()) {
      err = "bad power '" + std::string(p) + "' in unit '" + std::string(f) + "'";
      return false;
    }
  } else if (!find_unit(f)) {
    // trailing digits as a power: "m3", "s-2"
    std::size_t i = f.size();
    while (i > 0 && (std::isdigit(static_cast<unsigned char>(f[i - 1])) != 0)) --i;
    if (i > 0 && f[i - 1] == '-') --i;
    if (i > 0 && i < f.size()) {
      sym = f.substr(0, i);
      const std::string_view p = f.substr(i);
      std::from_chars(p.data(), p.data() + p.size(), power);
    }
  }
  const UnitDef* u = find_unit(sym);
  if (!u) {
    err = "unknown unit '" + std::string(sym) + "'";
    return false;
  }
  scale = std::pow(u->scale, power);
  dim = scaled(u->dim, power);
  return true;
}

}  // namespace

std::string si_name(const Dim& d) {
  if (d == kDimensionless) return "1 (dimensionless)";
  if (d == kPressure) return "Pa";
  if (d == kForce) return "N";
  if (d == kEnergy) return "J";
  std::ostringstream num, den;
  bool has_num = false, has_den = false;
  auto put = [&](const char* sym, int p) {
    if (p == 0) return;
    std::ostringstream& o = p > 0 ? num : den;
    bool& has = p > 0 ? has_num : has_den;
    if (has) o << '*';
    has = true;
    o << sym;
    if (std::abs(p) != 1) o << '^' << std::abs(p);
  };
  put("kg", d.m);
  put("m", d.l);
  put("s", d.t);
  put("K", d.k);
  const std::string n = has_num ? num.str() : std::string("1");
  return has_den ? n + "/" + den.str() : n;
}

bool parse_unit(std::string_view text, double& scale, Dim& dim, std::string& err) {
  text = trim(text);
  if (text.empty()) {
    err = "empty unit";
    return false;
  }
  scale = 1.0;
  dim = kDimensionless;
  bool denom = false;
  std::size_t i = 0;
  while (i <= text.size()) {
    std::size_t j = i;
    while (j < text.size() && text[j] != '*' && text[j] != '/' && text[j] != '.' && text[j] != ' ')
      ++j;
    const std::string_view f = text.substr(i, j - i);
    if (f.empty()) {
      err = "malformed unit '" + std::string(text) + "'";
      return false;
    }
    double s;
    Dim d;
    if (!parse_factor(f, s, d, err)) return false;
    if (denom) {
      scale /= s;
      dim = added(dim, scaled(d, -1));
    } else {
      scale *= s;
      dim = added(dim, d);
    }
    if (j >= text.size()) break;
    denom = text[j] == '/';
    i = j + 1;
  }
  return true;
}

bool parse_quantity(std::string_view text, Quantity& q, std::string& err) {
  text = trim(text);
  const std::string s(text);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str()) {
    err = "'" + s + "' does not start with a number";
    return false;
  }
  if (!std::isfinite(v)) {
    err = "'" + s + "' is not a finite number";
    return false;
  }
  const std::string_view rest = trim(std::string_view(end));
  if (rest.empty()) {
    q = {v, kDimensionless};
    return true;
  }
  double scale;
  Dim d;
  if (!parse_unit(rest, scale, d, err)) return false;
  q = {v * scale, d};
  return true;
}

bool system_scale(std::string_view system, const Dim& d, double& scale) {
  double l, m, t;
  if (system == "SI") {
    l = 1.0, m = 1.0, t = 1.0;
  } else if (system == "mm-ms-kg") {
    l = 1e-3, m = 1.0, t = 1e-3;
  } else if (system == "mm-s-t") {
    l = 1e-3, m = 1e3, t = 1.0;
  } else if (system == "mm-ms-g") {
    l = 1e-3, m = 1e-3, t = 1e-3;
  } else {
    return false;
  }
  scale = std::pow(l, d.l) * std::pow(m, d.m) * std::pow(t, d.t);
  return true;
}

}  // namespace blunt::units
