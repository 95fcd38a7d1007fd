#include "io/homogenize.hpp"

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include <fmt/format.h>

#include "io/toml_table.hpp"

namespace blunt {

namespace {

using io_detail::Ctx;
using io_detail::Tab;

double inertia(double d) { return std::numbers::pi * d * d * d * d / 64.0; }

HomogenizeSpec parse(const std::string& text, const std::string& name) {
  const toml::table root = io_detail::parse_toml(text, name);
  HomogenizeSpec spec;
  spec.file = name;
  Ctx ctx{name, ""};
  Tab top(root, "", ctx);
  {
    Tab h = top.sub("homogenize", true);
    spec.e_resin = h.quantity("resin_modulus", units::kPressure, 0.0, true);
    if (!(spec.e_resin > 0.0)) h.fail("resin_modulus", "must be positive");
    const std::string where = h.str("homogenised_diameter", "core");
    if (where == "core")
      spec.solid_is_core = true;
    else if (where == "outer")
      spec.solid_is_core = false;
    else
      h.fail("homogenised_diameter", "'" + where + "' is neither \"core\" nor \"outer\"");
    h.finish();
  }
  const toml::node* n = top.get("section");
  if (!n || !n->is_array_of_tables())
    top.fail_at(n, "section", "expected one or more [[section]] tables");
  std::size_t i = 0;
  for (const toml::node& x : *n->as_array()) {
    Tab t(*x.as_table(), "section[" + std::to_string(i++) + "]", ctx);
    SectionSpec s;
    s.line = static_cast<int>(x.source().begin.line);
    s.name = t.str("name", "", true);
    s.role = t.str("role", "", true);
    if (s.role != "bone" && s.role != "cartilage")
      t.fail("role", "'" + s.role + "' is neither \"bone\" nor \"cartilage\"");
    s.e_cortical = t.quantity("cortical_modulus", units::kPressure, 0.0, true);
    s.e_trabecular = t.quantity("trabecular_modulus", units::kPressure, 0.0, true);
    s.outer_diameter = t.quantity("outer_diameter", units::kLength, 0.0, true);
    s.core_diameter = t.quantity("core_diameter", units::kLength, 0.0, true);
    if (!(s.e_cortical > 0.0)) t.fail("cortical_modulus", "must be positive");
    if (!(s.e_trabecular > 0.0)) t.fail("trabecular_modulus", "must be positive");
    if (!(s.outer_diameter > 0.0)) t.fail("outer_diameter", "must be positive");
    if (!(s.core_diameter > 0.0 && s.core_diameter < s.outer_diameter))
      t.fail("core_diameter", "must be positive and smaller than outer_diameter");
    t.finish();
    spec.sections.push_back(s);
  }
  top.finish();
  return spec;
}

}  // namespace

HomogenizeSpec read_homogenize_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": error: cannot open the homogenisation file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path);
}

HomogenizeSpec read_homogenize_string(const std::string& text, const std::string& name) {
  return parse(text, name);
}

HomogenizeResult homogenize(const HomogenizeSpec& spec) {
  HomogenizeResult r;
  for (const SectionSpec& s : spec.sections) {
    SectionResult o;
    o.in = s;
    const double d = s.core_diameter, big = s.outer_diameter;
    o.d_sub = spec.solid_is_core ? d : big;
    o.i_sub = inertia(o.d_sub);
    o.e_sub = (s.e_cortical * (inertia(big) - inertia(d)) + s.e_trabecular * inertia(d)) / o.i_sub;
    if (s.role == "bone") {
      o.d_resin = std::pow(64.0 * o.e_sub * o.i_sub / (std::numbers::pi * spec.e_resin), 0.25);
      o.scale = o.d_resin / o.d_sub;
      o.e_resin = spec.e_resin;
      if (r.bone_scale == 0.0) r.bone_scale = o.scale;
    }
    r.sections.push_back(o);
  }
  for (SectionResult& o : r.sections) {
    if (o.in.role != "cartilage") continue;
    if (r.bone_scale == 0.0)
      throw InputError(
          fmt::format("{}:{}: error: section '{}': a cartilage section is enlarged "
                      "with the bone, but no bone section is given",
                      spec.file, o.in.line, o.in.name));
    o.scale = r.bone_scale;
    o.d_resin = o.d_sub * o.scale;
    o.e_resin = o.e_sub * o.i_sub / inertia(o.d_resin);  // Eq. 6
  }
  return r;
}

std::string homogenize_table(const HomogenizeResult& r) {
  std::string s = fmt::format("{:<20}{:>10}{:>12}{:>12}{:>9}{:>9}{:>13}{:>11}{:>8}{:>13}\n",
                              "section", "role", "E_cor[MPa]", "E_tra[MPa]", "D[mm]", "d[mm]",
                              "E_sub[MPa]", "D_res[mm]", "scale", "E_res[MPa]");
  for (const SectionResult& o : r.sections)
    s += fmt::format(
        "{:<20}{:>10}{:>12.1f}{:>12.1f}{:>9.3f}{:>9.3f}{:>13.1f}{:>11.3f}{:>8.4f}{:>13.2f}\n",
        o.in.name, o.in.role, o.in.e_cortical / 1e6, o.in.e_trabecular / 1e6,
        o.in.outer_diameter * 1e3, o.in.core_diameter * 1e3, o.e_sub / 1e6, o.d_resin * 1e3,
        o.scale, o.e_resin / 1e6);
  s += "E_sub: Eq. 1 on the homogenised diameter; D_res: Eq. 5 (bone) or the bone scale "
       "(cartilage);\n"
       "E_res: the resin (bone) or Eq. 6 (cartilage). Chaufer et al. 2023, Tables 1-2.\n";
  return s;
}

std::string homogenize_json(const HomogenizeResult& r) {
  std::string s = "{\n  \"units\": {\"modulus\": \"Pa\", \"length\": \"m\"},\n";
  s += fmt::format("  \"bone_scale\": {:.10g},\n  \"sections\": [\n", r.bone_scale);
  for (std::size_t i = 0; i < r.sections.size(); ++i) {
    const SectionResult& o = r.sections[i];
    s += fmt::format(
        "    {{\"name\": \"{}\", \"role\": \"{}\", \"e_cortical\": {:.10g}, \"e_trabecular\": "
        "{:.10g}, "
        "\"outer_diameter\": {:.10g}, \"core_diameter\": {:.10g}, \"homogenised_diameter\": "
        "{:.10g}, "
        "\"e_sub\": {:.10g}, \"resin_diameter\": {:.10g}, \"scale\": {:.10g}, \"e_resin\": "
        "{:.10g}}}{}\n",
        o.in.name, o.in.role, o.in.e_cortical, o.in.e_trabecular, o.in.outer_diameter,
        o.in.core_diameter, o.d_sub, o.e_sub, o.d_resin, o.scale, o.e_resin,
        i + 1 < r.sections.size() ? "," : "");
  }
  s += "  ]\n}\n";
  return s;
}

}  // namespace blunt
