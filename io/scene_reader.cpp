#include "io/scene_reader.hpp"
#include "io/keyword.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "engine/error.hpp"
#include "io/material_table.hpp"
#include "io/materials.hpp"
#include "io/toml_table.hpp"
#include "io/thorax_scene.hpp"
#include "io/units.hpp"

namespace blunt {

namespace io_detail {

HourglassParams read_hourglass(Tab& h, const std::string& default_form) {
  const std::string form = h.str("form", default_form);
  std::optional<double> c;
  if (h.has("coefficient")) c = h.number("coefficient", 0.0);
  const HourglassChoice hc = hourglass_choice(form, c);
  if (!hc.bad_key.empty()) h.fail(hc.bad_key, hc.why);
  h.finish();
  return hc.params;
}

}  // namespace io_detail

HourglassChoice hourglass_choice(const std::string& form, std::optional<double> coefficient) {
  // physical: 1 is the element's own bending stiffness (kernels/hourglass.hpp)
  const bool phys = form == "physical";
  const double c = coefficient.value_or(phys ? 1.0 : 0.1);
  HourglassChoice out;
  if (form == "viscous")
    out.params = {c, 0.0, 0.0};
  else if (form == "stiffness")
    out.params = {0.0, c, 0.0};
  else if (phys)
    out.params = {0.0, 0.0, c};
  else if (form != "none")
    return {{}, "form", "unknown hourglass form '" + form + "' (viscous, stiffness, physical, none)"};
  if (!phys && !(c >= 0.0 && c <= 0.5)) return {{}, "coefficient", "must be in [0, 0.5]"};
  if (phys && !(c > 0.0 && c <= 1.0))
    return {{}, "coefficient", "must be in (0, 1] for the physical form (1: the exact bending stiffness)"};
  return out;
}


namespace {

using io_detail::Ctx;
using io_detail::Tab;
using units::Dim;

template <class V>
std::string names_of(const V& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x.name;
  return s.empty() ? "none defined" : "known: " + s;
}

// A name or an array of names under key (none: empty), each with its node (for messages);
// `what` names the kind in the messages ("part", "particle set").
std::vector<std::pair<const toml::node*, std::string>> read_names(Tab& t, std::string_view key,
                                                                  const std::string& what) {
  std::vector<std::pair<const toml::node*, std::string>> names;
  const toml::node* n = t.get(key);
  if (!n) return names;
  if (n->is_string()) {
    names.emplace_back(n, std::string(*n->value<std::string>()));
  } else if (const toml::array* a = n->as_array()) {
    for (const toml::node& x : *a) {
      if (!x.is_string()) t.fail_at(&x, key, "expected " + what + " names (strings)");
      names.emplace_back(&x, std::string(*x.value<std::string>()));
    }
  } else {
    t.fail_at(n, key, "expected a " + what + " name or an array of " + what + " names");
  }
  return names;
}

// The same resolved to indices into `list` (anything with a name): unknown names are errors.
template <class V>
std::vector<int> read_refs(Tab& t, std::string_view key, const V& list, const std::string& what) {
  std::vector<int> out;
  for (auto& [node, name] : read_names(t, key, what)) {
    const int i = index_of_name(list, name);
    if (i < 0) t.fail_at(node, key, "unknown " + what + " '" + name + "' (" + names_of(list) + ")");
    out.push_back(i);
  }
  return out;
}

std::vector<int> read_part_list(Tab& t, std::string_view key, const SceneSpec& spec) {
  return read_refs(t, key, spec.parts, "part");
}

BoxSpec read_box(Tab t) {
  BoxSpec b;
  b.min = t.vec3("min", units::kLength, {}, true);
  b.max = t.vec3("max", units::kLength, {}, true);
  for (int i = 0; i < 3; ++i)
    if (b.min[static_cast<std::size_t>(i)] > b.max[static_cast<std::size_t>(i)])
      t.fail("max", "box max is below box min");
  t.finish();
  return b;
}

VelocityField read_field(Tab& t) {
  VelocityField f;
  f.velocity = t.vec3("velocity", units::kVelocity, {});
  f.origin = t.vec3("origin", units::kLength, {});
  if (const toml::node* n = t.get("gradient")) {
    const toml::array* a = n->as_array();
    if (!a || a->size() != 3) t.fail_at(n, "gradient", "expected a 3x3 array (rows), in 1/s");
    for (std::size_t i = 0; i < 3; ++i) {
      const toml::array* row = a->get(i)->as_array();
      if (!row || row->size() != 3) t.fail_at(a->get(i), "gradient", "expected a row of 3");
      for (std::size_t j = 0; j < 3; ++j)
        f.gradient[i][j] = t.quantity_of(*row->get(j), "gradient", units::kRate);
    }
  }
  return f;
}

int node_set_ref(Tab& t, std::string_view key, const SceneSpec& spec, bool required) {
  const std::string name = t.str(key, "", required);
  if (name.empty()) return -1;
  const int i = index_of_name(spec.node_sets, name);
  if (i < 0) t.fail(key, "unknown node set '" + name + "' (" + names_of(spec.node_sets) + ")");
  return i;
}

std::uint8_t read_dofs_key(Tab& t, std::string_view key) {
  const std::string s = t.str(key, "xyz");
  std::uint8_t m = 0;
  for (char c : s) {
    if (c == 'x')
      m |= kDofX;
    else if (c == 'y')
      m |= kDofY;
    else if (c == 'z')
      m |= kDofZ;
    else
      t.fail(key, "'" + s + "' must be made of x, y and z");
  }
  if (m == 0) t.fail(key, "no direction given");
  return m;
}

std::uint8_t read_dofs(Tab& t) { return read_dofs_key(t, "dofs"); }

std::vector<int> read_components(Tab& t, bool stress) {
  static const char* const axis[3] = {"x", "y", "z"};
  static const char* const voigt[6] = {"xx", "yy", "zz", "xy", "yz", "zx"};
  std::vector<std::string> items;
  const toml::node* n = t.get("components");
  if (!n) {
    items = stress ? std::vector<std::string>{"xx", "yy", "zz", "xy", "yz", "zx"}
                   : std::vector<std::string>{"x", "y", "z"};
  } else if (n->is_string()) {
    const std::string s(*n->value<std::string>());
    if (stress) {
      std::istringstream is(s);
      std::string w;
      while (is >> w) items.push_back(w);
    } else {
      for (char c : s) items.emplace_back(1, c);
    }
  } else if (const toml::array* a = n->as_array()) {
    for (const toml::node& x : *a) {
      if (!x.is_string()) t.fail_at(&x, "components", "expected strings");
      items.emplace_back(*x.value<std::string>());
    }
  } else {
    t.fail_at(n, "components", "expected a string or an array of strings");
  }
  std::vector<int> out;
  for (const std::string& it : items) {
    int found = -1;
    const int count = stress ? 6 : 3;
    for (int i = 0; i < count; ++i)
      if (it == (stress ? voigt[i] : axis[i])) found = i;
    if (found < 0)
      t.fail("components", "unknown component '" + it + "' (use " +
                               (stress ? "xx yy zz xy yz zx" : "x, y, z") + ")");
    out.push_back(found);
  }
  return out;
}

// The unit and the nodes of a [parts.NAME] mesh table (nodes optional for shells, whose quads
// may use the nodes of earlier parts' meshes).
MeshSpec read_mesh_nodes(Tab& m, const Ctx& ctx, bool nodes_required) {
  const std::string unit = m.str("unit", "", ctx.system.empty());
  double scale = 1.0;
  units::Dim dim;
  std::string err;
  if (!unit.empty()) {
    if (!units::parse_unit(unit, scale, dim, err)) m.fail("unit", err);
    if (!(dim == units::kLength)) m.fail("unit", "'" + unit + "' is not a length unit");
  } else {
    units::system_scale(ctx.system, units::kLength, scale);
  }
  MeshSpec ms;
  if (!nodes_required && !m.has("nodes")) return ms;
  const toml::array* nodes = m.require("nodes").as_array();
  if (!nodes) m.fail("nodes", "expected an array of [id, x, y, z]");
  for (const toml::node& row : *nodes) {
    const toml::array* r = row.as_array();
    if (!r || r->size() != 4 || !r->get(0)->is_integer() || !r->get(1)->is_number() ||
        !r->get(2)->is_number() || !r->get(3)->is_number())
      m.fail_at(&row, "nodes", "expected [id, x, y, z] with an integer id");
    ms.node_ids.push_back(*r->get(0)->value<std::int64_t>());
    ms.nodes.push_back({*r->get(1)->value<double>() * scale, *r->get(2)->value<double>() * scale,
                        *r->get(3)->value<double>() * scale});
  }
  return ms;
}

// The N positive integers of a table's "divisions" (a block's or a plate's).
template <std::size_t N>
std::array<int, N> read_divisions(Tab& t) {
  const toml::array* a = t.require("divisions").as_array();
  if (!a || a->size() != N) t.fail("divisions", "expected " + std::to_string(N) + " integers");
  std::array<int, N> out{};
  for (std::size_t i = 0; i < N; ++i) {
    const toml::node* x = a->get(i);
    if (!x->is_integer() || *x->value<std::int64_t>() < 1 || *x->value<std::int64_t>() > 100000)
      t.fail_at(x, "divisions", "expected positive integers");
    out[i] = static_cast<int>(*x->value<std::int64_t>());
  }
  return out;
}

// The elements of a mesh table: rows [id, n1, ..., nN] of integer ids under key.
template <std::size_t N>
void read_cells(Tab& m, const char* key, std::vector<std::int64_t>& ids,
                std::vector<std::array<std::int64_t, N>>& cells) {
  const std::string form = N == 8 ? "[id, n1, ..., n8]" : "[id, n1, n2, n3, n4]";
  const toml::array* rows = m.require(key).as_array();
  if (!rows) m.fail(key, "expected an array of " + form);
  for (const toml::node& row : *rows) {
    const toml::array* r = row.as_array();
    if (!r || r->size() != N + 1) m.fail_at(&row, key, "expected " + form);
    std::array<std::int64_t, N> c{};
    for (std::size_t k = 0; k <= N; ++k)
      if (!r->get(k)->is_integer()) m.fail_at(&row, key, "expected integer ids");
    for (std::size_t k = 0; k < N; ++k) c[k] = *r->get(k + 1)->value<std::int64_t>();
    ids.push_back(*r->get(0)->value<std::int64_t>());
    cells.push_back(c);
  }
  if (cells.empty()) m.fail(key, "no element given");
}

// A part's mesh table: hexahedra, or the quads of a shell part.
MeshSpec read_mesh(Tab& t, const Ctx& ctx, bool hexes) {
  Tab m = t.sub("mesh");
  MeshSpec ms = read_mesh_nodes(m, ctx, hexes);
  if (hexes)
    read_cells(m, "hexes", ms.hex_ids, ms.hexes);
  else
    read_cells(m, "quads", ms.quad_ids, ms.quads);
  m.finish();
  return ms;
}

// The keys of a shell part (element = "shell"): thickness, points, hourglass and exactly one of
// plate, mesh (with quads) or skin (scenes/README.md, "Shells").
void read_shell_part(Tab& t, PartSpec& p, const SceneSpec& spec, const Ctx& ctx) {
  const MaterialSpec& mat = spec.materials[static_cast<std::size_t>(p.material)];
  if (mat.model != "elastic" && mat.model != "johnson_cook")
    t.fail("material", "material '" + mat.name + "' is " + mat.model +
                           "; shells support the elastic and johnson_cook models");
  if (t.has("bulk_viscosity")) t.fail("bulk_viscosity", "shell parts have no bulk viscosity");
  ShellSpec sh;
  sh.thickness = t.quantity("thickness", units::kLength, 0.0, true);
  if (!(sh.thickness > 0.0)) t.fail("thickness", "must be positive");
  const std::int64_t points = t.integer("integration_points", 5);
  if (points < 1 || points > kShellMaxPoints)
    t.fail("integration_points", "must be 1 to " + std::to_string(kShellMaxPoints));
  sh.points = static_cast<int>(points);
  const std::int64_t fp = t.integer("failure_points", sh.points / 2 + 1);
  if (fp < 1 || fp > sh.points)
    t.fail("failure_points", "must be 1 to integration_points (" + std::to_string(sh.points) + ")");
  sh.failure_points = static_cast<int>(fp);
  if (t.has("block")) t.fail("block", "a shell part takes 'plate', 'mesh' or 'skin'");
  const int n_geo = int(t.has("plate")) + int(t.has("mesh")) + int(t.has("skin"));
  if (n_geo != 1)
    t.fail_at(nullptr, "",
              "shell part '" + p.name + "' needs exactly one of 'plate', 'mesh' or 'skin'");
  if (t.has("plate")) {
    Tab pl = t.sub("plate");
    PlateSpec ps;
    ps.origin = pl.vec3("origin", units::kLength, {});
    ps.edge1 = pl.vec3("edge1", units::kLength, {}, true);
    ps.edge2 = pl.vec3("edge2", units::kLength, {}, true);
    const std::array<double, 3>& a = ps.edge1;
    const std::array<double, 3>& b = ps.edge2;
    const double n[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                         a[0] * b[1] - a[1] * b[0]};
    if (!(n[0] * n[0] + n[1] * n[1] + n[2] * n[2] > 0.0))
      pl.fail("edge2", "edge1 and edge2 must span a plane (not zero, not parallel)");
    ps.divisions = read_divisions<2>(pl);
    pl.finish();
    sh.plate = ps;
  } else if (t.has("skin")) {
    const std::string of = t.str("skin", "", true);
    sh.skin_of = index_of_name(spec.parts, of);
    if (sh.skin_of < 0)
      t.fail("skin", "unknown part '" + of +
                         "' (the solid part must be declared before its skin; " +
                         names_of(spec.parts) + ")");
    if (spec.parts[static_cast<std::size_t>(sh.skin_of)].shell)
      t.fail("skin", "part '" + of + "' is a shell part; a skin covers the faces of hexahedra");
  } else {
    p.mesh = read_mesh(t, ctx, false);
  }
  p.shell = sh;
}

SceneSpec read_table(const toml::table& root, const std::string& file, const std::string& text) {
  SceneSpec spec;
  spec.file = file;
  spec.text = text;
  Ctx ctx{file, ""};
  Tab top(root, "", ctx);
  std::string library;  // the material library file

  {
    Tab s = top.sub("scene");
    spec.title = s.str("title", "");
    ctx.system = s.str("units", "");
    library = s.str("material_library", "");
    if (library.empty()) {
      library = default_material_library();
    } else if (!std::filesystem::path(library).is_absolute()) {
      // relative to the scene file
      library = (std::filesystem::path(file).parent_path() / library).lexically_normal().string();
    }
    double scale;
    if (!ctx.system.empty() && !units::system_scale(ctx.system, units::kLength, scale))
      s.fail("units",
             "unknown unit system '" + ctx.system + "' (use SI, mm-ms-kg, mm-s-t or mm-ms-g)");
    // the model from an LS-DYNA keyword deck (io/keyword.hpp), before the scene's own sections
    // so that they can refer to its parts, sets and materials
    const std::string deck = s.str("deck", "");
    KeywordOptions ko;
    ko.units = s.str("deck_units", "SI");
    ko.strict = s.boolean("deck_strict", false);
    s.finish();
    if (!deck.empty()) {
      const std::filesystem::path dp = std::filesystem::path(deck).is_absolute()
                                           ? std::filesystem::path(deck)
                                           : std::filesystem::path(file).parent_path() / deck;
      const KeywordDeck d = read_keyword_file(dp.lexically_normal().string(), ko);
      spec.warnings = d.warnings;
      deck_to_scene(d, spec, &spec.warnings);
    }
  }
  if (top.has("thorax")) {  // the procedural thorax (io/thorax_scene.hpp)
    Tab t = top.sub("thorax");
    io_detail::read_thorax(t, spec, library);
  }
  {
    const bool from_deck = spec.end_time > 0.0;
    Tab r = top.sub("run", !from_deck);
    spec.end_time = r.quantity("end_time", units::kTime, spec.end_time, !from_deck);
    if (!(spec.end_time > 0.0)) r.fail("end_time", "must be positive");
    spec.dt_safety = r.number("time_step_safety", spec.dt_safety);
    if (!(spec.dt_safety > 0.0 && spec.dt_safety <= 1.0))
      r.fail("time_step_safety", "must be in (0, 1]");
    spec.dt_fixed = r.quantity("time_step", units::kTime, 0.0);
    if (spec.dt_fixed < 0.0) r.fail("time_step", "must be positive");
    spec.max_cycles = r.integer("max_cycles", spec.max_cycles);
    if (spec.max_cycles < 0) r.fail("max_cycles", "must not be negative");
    r.finish();
  }
  {
    Tab o = top.sub("output");
    spec.history_interval = o.quantity("history_interval", units::kTime, 0.0);
    if (spec.history_interval < 0.0) o.fail("history_interval", "must not be negative");
    spec.field_interval = o.quantity("field_interval", units::kTime, 0.0);
    if (spec.field_interval < 0.0) o.fail("field_interval", "must not be negative");
    spec.checkpoint_interval = o.quantity("checkpoint_interval", units::kTime, 0.0);
    if (spec.checkpoint_interval < 0.0) o.fail("checkpoint_interval", "must not be negative");
    spec.field_parts_loc = o.loc();  // the names are resolved once the parts are read
    for (auto& [node, name] : read_names(o, "field_parts", "part")) spec.field_parts.push_back(name);
    o.finish();
  }
  {
    Tab mats = top.sub("materials", spec.materials.empty());  // a deck brings its own
    io_detail::LibraryCache lib{library, nullptr, {}};
    for (const std::string& name : mats.keys_in_order()) {
      MaterialSpec ms = io_detail::read_scene_material(mats, name, lib);
      const int existing = index_of_name(spec.materials, name);  // a deck's or the thorax's: replaced
      if (existing >= 0)
        spec.materials[static_cast<std::size_t>(existing)] = std::move(ms);
      else
        spec.materials.push_back(std::move(ms));
    }
    if (spec.materials.empty()) mats.fail_at(nullptr, "", "[materials] defines no material");
  }
  {
    Tab parts = top.sub("parts", !top.has("particles") && spec.parts.empty());  // parts, particles, a deck
    for (const std::string& name : parts.keys_in_order()) {
      Tab t = parts.sub(name);
      PartSpec p;
      p.name = name;
      p.loc = t.loc();
      const std::string mat = t.str("material", "", true);
      p.material = index_of_name(spec.materials, mat);
      if (p.material < 0)
        t.fail("material", "unknown material '" + mat + "' (" + names_of(spec.materials) + ")");
      if (t.has("hourglass")) {
        Tab h = t.sub("hourglass");
        p.hourglass = io_detail::read_hourglass(h, "viscous");
      }
      if (t.has("bulk_viscosity") && t.str("element", "hex") != "shell") {
        Tab b = t.sub("bulk_viscosity");
        p.bulk.c_quad = b.number("quadratic", 1.5);
        p.bulk.c_lin = b.number("linear", 0.06);
        if (p.bulk.c_quad < 0.0 || p.bulk.c_lin < 0.0) b.fail("quadratic", "must not be negative");
        b.finish();
      }
      const std::string element = t.str("element", "hex");
      if (element != "hex" && element != "shell")
        t.fail("element", "unknown element type '" + element + "' (hex, shell)");
      if (element == "shell") {  // a shell part (kernels/shell4.hpp)
        read_shell_part(t, p, spec, ctx);
        t.finish();
        spec.parts.push_back(std::move(p));
        continue;
      }
      const bool has_block = t.has("block"), has_mesh = t.has("mesh");
      if (has_block == has_mesh)
        t.fail_at(nullptr, "", "part '" + name + "' needs exactly one of 'block' or 'mesh'");
      if (has_block) {
        Tab b = t.sub("block");
        BlockSpec bs;
        bs.origin = b.vec3("origin", units::kLength, {});
        bs.size = b.vec3("size", units::kLength, {}, true);
        for (std::size_t i = 0; i < 3; ++i)
          if (!(bs.size[i] > 0.0)) b.fail("size", "must be positive in every direction");
        if (b.has("first_cell")) {  // graded: cells growing from one end of each axis
          if (b.has("divisions")) b.fail("divisions", "give either 'divisions' or 'first_cell'");
          bs.first_cell = b.vec3("first_cell", units::kLength, {}, true);
          bs.growth = b.number("growth", 1.2);
          if (!(bs.growth >= 1.0 && bs.growth <= 2.0)) b.fail("growth", "must be in [1, 2]");
          const std::array<std::string, 3> ends = b.str_array3("grade_from", {"min", "min", "min"});
          for (std::size_t i = 0; i < 3; ++i) {
            if (!(bs.first_cell[i] > 0.0 && bs.first_cell[i] <= bs.size[i]))
              b.fail("first_cell", "must be positive and at most the size in every direction");
            if (ends[i] != "min" && ends[i] != "max")
              b.fail("grade_from", "expected \"min\" or \"max\" for each axis, got '" + ends[i] + "'");
            bs.from_max[i] = ends[i] == "max";
            if (bs.size[i] / bs.first_cell[i] > 1e5) b.fail("first_cell", "too small for the size");
          }
        } else {
          bs.divisions = read_divisions<3>(b);
        }
        b.finish();
        p.block = bs;
      } else {
        p.mesh = read_mesh(t, ctx, true);
      }
      t.finish();
      spec.parts.push_back(std::move(p));
    }
    if (spec.parts.empty() && !top.has("particles")) parts.fail_at(nullptr, "", "[parts] defines no part");
  }
  {
    Tab sets = top.sub("node_sets");
    for (const std::string& name : sets.keys_in_order()) {
      Tab t = sets.sub(name);
      NodeSetSpec s;
      s.name = name;
      s.loc = t.loc();
      s.parts = read_part_list(t, "part", spec);
      s.tolerance = t.quantity("tolerance", units::kLength, 0.0);
      int n_sel = 0;
      if (t.has("face")) {
        ++n_sel;
        const std::string f = t.str("face", "");
        if (f.size() != 2 || (f[0] < 'x' || f[0] > 'z') || (f[1] != '-' && f[1] != '+'))
          t.fail("face", "'" + f + "' is not a face (use x-, x+, y-, y+, z-, z+)");
        s.select = NodeSetSpec::Select::Face;
        s.face_axis = f[0] - 'x';
        s.face_max = f[1] == '+';
      }
      if (t.has("box")) {
        ++n_sel;
        s.select = NodeSetSpec::Select::Box;
        s.box = read_box(t.sub("box"));
      }
      if (t.has("nodes")) {
        ++n_sel;
        s.select = NodeSetSpec::Select::Ids;
        const toml::array* a = t.get("nodes")->as_array();
        if (!a) t.fail("nodes", "expected an array of node ids");
        for (const toml::node& x : *a) {
          if (!x.is_integer()) t.fail_at(&x, "nodes", "expected integer node ids");
          s.ids.push_back(*x.value<std::int64_t>());
        }
      }
      if (t.boolean("all", false)) {
        ++n_sel;
        s.select = NodeSetSpec::Select::All;
      }
      if (n_sel != 1)
        t.fail_at(nullptr, "",
                  "node set '" + name + "' needs exactly one of face, box, nodes, all = true");
      t.finish();
      spec.node_sets.push_back(std::move(s));
    }
  }
  {
    Tab sets = top.sub("element_sets");
    for (const std::string& name : sets.keys_in_order()) {
      Tab t = sets.sub(name);
      ElementSetSpec s;
      s.name = name;
      s.loc = t.loc();
      s.parts = read_part_list(t, "part", spec);
      if (t.has("box")) s.box = read_box(t.sub("box"));
      t.finish();
      spec.element_sets.push_back(std::move(s));
    }
  }
  {
    // SPH particle sets (scenes/particle_fill.hpp) and the SPH options (engine/sph.hpp)
    Tab pt = top.sub("particles");
    for (const std::string& name : pt.keys_in_order()) {
      Tab t = pt.sub(name);
      ParticleSpec ps;
      ps.name = name;
      ps.loc = t.loc();
      if (index_of_name(spec.parts, name) >= 0)
        t.fail_at(nullptr, "", "the name '" + name + "' is already a part");
      const std::string mat = t.str("material", "", true);
      ps.material = index_of_name(spec.materials, mat);
      if (ps.material < 0)
        t.fail("material", "unknown material '" + mat + "' (" + names_of(spec.materials) + ")");
      const MaterialSpec& ms = spec.materials[static_cast<std::size_t>(ps.material)];
      if (!(ms.density > 0.0 && ms.young > 0.0))
        t.fail("material", "material '" + mat + "' has no density and Young's modulus for SPH");
      ps.fluid = t.boolean("fluid", false);
      ps.spacing = t.quantity("spacing", units::kLength, 0.0, true);
      if (!(ps.spacing > 0.0)) t.fail("spacing", "must be positive");
      ps.h_factor = t.number("h_factor", 1.2);
      if (!(ps.h_factor >= 0.8 && ps.h_factor <= 3.0)) t.fail("h_factor", "must be in [0.8, 3]");
      if (t.has("box") == t.has("ellipsoid"))
        t.fail_at(nullptr, "", "give exactly one of 'box' or 'ellipsoid' (the region to fill)");
      if (t.has("box")) {
        ps.box = read_box(t.sub("box"));
      } else {
        Tab e = t.sub("ellipsoid");
        ps.centre = e.vec3("centre", units::kLength, {}, true);
        ps.semi_axes = e.vec3("semi_axes", units::kLength, {}, true);
        for (double a : ps.semi_axes)
          if (!(a > 0.0)) e.fail("semi_axes", "must be positive");
        e.finish();
      }
      ps.minus_parts = read_part_list(t, "minus_parts", spec);
      ps.velocity = t.vec3("velocity", units::kVelocity, {});
      t.finish();
      spec.particles.push_back(std::move(ps));
    }
    Tab sp = top.sub("sph");
    spec.sph.kernel = sp.str("kernel", "cubic_spline");
    if (spec.sph.kernel != "cubic_spline" && spec.sph.kernel != "wendland_c2")
      sp.fail("kernel", "unknown kernel '" + spec.sph.kernel + "' (cubic_spline, wendland_c2)");
    spec.sph.alpha = sp.number("alpha", 1.0);
    spec.sph.beta = sp.number("beta", 2.0);
    if (spec.sph.alpha < 0.0 || spec.sph.beta < 0.0) sp.fail("alpha", "alpha and beta must not be negative");
    spec.sph.artificial_stress = sp.boolean("artificial_stress", true);
    spec.sph.gradient_correction = sp.boolean("gradient_correction", true);
    spec.sph.shepard_interval = sp.integer("shepard_interval", 0);
    if (spec.sph.shepard_interval < 0) sp.fail("shepard_interval", "must not be negative");
    spec.sph.cfl = sp.number("cfl", 0.3);
    if (!(spec.sph.cfl > 0.0 && spec.sph.cfl <= 1.0)) sp.fail("cfl", "must be in (0, 1]");
    spec.sph.subcycles = sp.integer("subcycles", 1);
    if (spec.sph.subcycles < 1 || spec.sph.subcycles > 1000)
      sp.fail("subcycles",
              "must be an integer from 1 to 1000 (solver cycles per evaluation of the "
              "particles' forces)");
    sp.finish();
  }
  {
    // analytic rigid bodies (kernels/rigid_surface.hpp)
    Tab rig = top.sub("rigid");
    for (const std::string& name : rig.keys_in_order()) {
      Tab t = rig.sub(name);
      RigidSpec r;
      r.name = name;
      r.loc = t.loc();
      if (t.has("part") == t.has("shape"))
        t.fail_at(nullptr, "", "give exactly one of 'shape' (an analytic body) or 'part' (a rigid part)");
      if (t.has("part")) {  // a rigid part of hexahedra (engine/rigid.hpp)
        const std::string part = t.str("part", "", true);
        r.part = index_of_name(spec.parts, part);
        if (r.part < 0) t.fail("part", "unknown part '" + part + "' (" + names_of(spec.parts) + ")");
        for (const RigidSpec& o : spec.rigid)
          if (o.part == r.part) t.fail("part", "part '" + part + "' is already rigid body '" + o.name + "'");
        r.fixed = t.boolean("fixed", false);
        if (!r.fixed) {
          r.mass = t.quantity("mass", units::kMass, 0.0);
          if (t.has("mass") && !(r.mass > 0.0)) t.fail("mass", "must be positive");
          r.velocity = t.vec3("velocity", units::kVelocity, {});
          r.rotates = t.boolean("rotate", true);
          if (r.rotates) r.omega = t.vec3("angular_velocity", units::kRate, {});
          if (t.has("translate")) r.free_dofs = read_dofs_key(t, "translate");
        } else {
          for (const char* k : {"mass", "velocity", "angular_velocity"})
            if (t.has(k)) t.fail(k, "a fixed body has no mass or velocity");
        }
        t.finish();
        spec.rigid.push_back(r);
        continue;
      }
      const std::string shape = t.str("shape", "", true);
      if (shape == "plane")
        r.shape.kind = RigidShapeKind::Plane;
      else if (shape == "sphere")
        r.shape.kind = RigidShapeKind::Sphere;
      else if (shape == "cylinder")
        r.shape.kind = RigidShapeKind::Cylinder;
      else
        t.fail("shape", "unknown rigid shape '" + shape + "' (plane, sphere, cylinder)");
      r.centre = t.vec3("centre", units::kLength, {}, true);
      if (r.shape.kind != RigidShapeKind::Sphere) {
        const std::array<double, 3> a =
            t.vec3(r.shape.kind == RigidShapeKind::Plane ? "normal" : "axis",
                   units::kDimensionless, {}, true);
        const double len = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
        if (!(len > 0.0))
          t.fail(r.shape.kind == RigidShapeKind::Plane ? "normal" : "axis", "must not be zero");
        r.shape.axis = {a[0] / len, a[1] / len, a[2] / len};
      }
      if (r.shape.kind != RigidShapeKind::Plane) {
        r.shape.radius = t.quantity("radius", units::kLength, 0.0, true);
        if (!(r.shape.radius > 0.0)) t.fail("radius", "must be positive");
      }
      if (r.shape.kind == RigidShapeKind::Cylinder) {
        r.shape.half_length = 0.5 * t.quantity("length", units::kLength, 0.0, true);
        if (!(r.shape.half_length > 0.0)) t.fail("length", "must be positive");
        r.shape.edge_radius = t.quantity("edge_radius", units::kLength, 0.0);
        if (r.shape.edge_radius < 0.0 ||
            r.shape.edge_radius >= std::min(r.shape.radius, r.shape.half_length))
          t.fail("edge_radius", "must be in [0, min(radius, length / 2))");
      }
      r.fixed = t.boolean("fixed", false);
      if (!r.fixed) {
        r.mass = t.quantity("mass", units::kMass, 0.0, true);
        if (!(r.mass > 0.0)) t.fail("mass", "must be positive");
        r.velocity = t.vec3("velocity", units::kVelocity, {});
        if (t.has("translate")) r.free_dofs = read_dofs_key(t, "translate");
      } else if (t.has("mass") || t.has("velocity")) {
        t.fail(t.has("mass") ? "mass" : "velocity", "a fixed body has no mass or velocity");
      }
      t.finish();
      spec.rigid.push_back(r);
    }
  }
  auto each_table = [&](std::string_view key, auto&& fn) {
    const toml::node* n = top.get(key);
    if (!n) return;
    const toml::array* a = n->as_array();
    if (!a || !a->is_array_of_tables())
      top.fail_at(n, key, "expected an array of tables ([[" + std::string(key) + "]])");
    std::size_t i = 0;
    for (const toml::node& x : *a) {
      Tab t(*x.as_table(), std::string(key) + "[" + std::to_string(i++) + "]", ctx);
      fn(t);
      t.finish();
    }
  };
  each_table("initial_velocity", [&](Tab& t) {
    InitialVelocitySpec iv;
    iv.loc = t.loc();
    const std::string part = t.str("part", "");
    if (!part.empty()) {
      iv.part = index_of_name(spec.parts, part);
      if (iv.part < 0) t.fail("part", "unknown part '" + part + "' (" + names_of(spec.parts) + ")");
    }
    iv.node_set = node_set_ref(t, "node_set", spec, false);
    if ((iv.part >= 0) == (iv.node_set >= 0))
      t.fail_at(nullptr, "", "give exactly one of 'part' or 'node_set'");
    iv.field = read_field(t);
    spec.initial_velocities.push_back(iv);
  });
  each_table("boundary", [&](Tab& t) {
    BoundarySpec b;
    b.loc = t.loc();
    b.node_set = node_set_ref(t, "node_set", spec, true);
    const std::string type = t.str("type", "", true);
    if (type == "fixed")
      b.fixed = true;
    else if (type == "velocity")
      b.fixed = false;
    else
      t.fail("type", "unknown boundary type '" + type + "' (fixed, velocity)");
    b.dofs = read_dofs(t);
    if (t.has("rotations")) b.rot_dofs = read_dofs_key(t, "rotations");  // shell nodes
    if (!b.fixed) {
      if (!t.has("velocity") && !t.has("gradient"))
        t.fail_at(nullptr, "", "a velocity boundary needs 'velocity' and/or 'gradient'");
      b.field = read_field(t);
      b.ramp_time = t.quantity("ramp_time", units::kTime, 0.0);
      if (b.ramp_time < 0.0) t.fail("ramp_time", "must not be negative");
    }
    spec.boundaries.push_back(b);
  });
  each_table("history", [&](Tab& t) {
    HistorySpec h;
    h.loc = t.loc();
    const std::string q = t.str("quantity", "", true);
    if (q == "displacement")
      h.kind = ProbeKind::Displacement;
    else if (q == "velocity")
      h.kind = ProbeKind::Velocity;
    else if (q == "reaction")
      h.kind = ProbeKind::Reaction;
    else if (q == "stress")
      h.kind = ProbeKind::Stress;
    else
      t.fail("quantity", "unknown quantity '" + q + "' (displacement, velocity, reaction, stress)");
    if (h.kind == ProbeKind::Stress) {
      const std::string es = t.str("element_set", "", true);
      h.set = index_of_name(spec.element_sets, es);
      if (h.set < 0)
        t.fail("element_set",
               "unknown element set '" + es + "' (" + names_of(spec.element_sets) + ")");
    } else {
      h.set = node_set_ref(t, "node_set", spec, true);
    }
    h.components = read_components(t, h.kind == ProbeKind::Stress);
    spec.histories.push_back(h);
  });
  each_table("contact", [&](Tab& t) {
    ContactSpec c;
    c.loc = t.loc();
    c.master_parts = read_part_list(t, "master_parts", spec);
    if (c.master_parts.empty() == !t.has("master"))
      t.fail_at(nullptr, "", "give exactly one of 'master' (a rigid body) or 'master_parts'");
    if (c.master_parts.empty()) {
      const std::string master = t.str("master", "", true);
      c.master = index_of_name(spec.rigid, master);
      if (c.master < 0)
        t.fail("master", "unknown rigid body '" + master + "' (" + names_of(spec.rigid) + ")");
      const int part = spec.rigid[static_cast<std::size_t>(c.master)].part;
      if (part >= 0) {  // a rigid part: node-to-segment contact with its faces
        c.master = -1;
        c.master_parts = {part};
      }
    }
    if (!c.master_parts.empty()) {
      c.two_way = t.boolean("two_way", true);
    }
    c.slave_parts = read_part_list(t, "slave_parts", spec);
    c.slave_node_set = node_set_ref(t, "slave_node_set", spec, false);
    c.slave_particles = read_refs(t, "slave_particles", spec.particles, "particle set");
    if (int(!c.slave_parts.empty()) + int(c.slave_node_set >= 0) + int(!c.slave_particles.empty()) != 1)
      t.fail_at(nullptr, "", "give exactly one of 'slave_parts', 'slave_node_set' or 'slave_particles'");
    if (!c.slave_particles.empty()) c.two_way = false;  // particles have no faces
    c.penalty = t.number("penalty", 0.5);
    if (!(c.penalty > 0.0 && c.penalty <= 2.0)) t.fail("penalty", "must be in (0, 2]");
    c.thickness = t.quantity("thickness", units::kLength, 0.0);
    if (c.thickness < 0.0) t.fail("thickness", "must not be negative");
    c.damping = t.number("damping", 0.0);
    if (c.damping < 0.0 || c.damping > 1.0) t.fail("damping", "must be in [0, 1]");
    const std::string ip = t.str("initial_penetration", "report");
    if (ip != "report" && ip != "remove")
      t.fail("initial_penetration", "expected \"report\" or \"remove\", got '" + ip + "'");
    c.remove_penetration = ip == "remove";
    c.stiffness = t.str("stiffness", "mass");
    if (c.stiffness != "mass" && c.stiffness != "element" && c.stiffness != "max")
      t.fail("stiffness", "expected \"mass\", \"element\" or \"max\", got '" + c.stiffness + "'");
    if (c.stiffness != "mass" && c.master_parts.empty())
      t.fail("stiffness", "the element stiffness needs master faces of parts ('master_parts')");
    c.element_scale = t.number("element_scale", 0.1);
    if (!(c.element_scale > 0.0 && c.element_scale <= 1.0)) t.fail("element_scale", "must be in (0, 1]");
    c.friction = t.number("friction", 0.0);
    if (!(c.friction >= 0.0 && c.friction <= 2.0)) t.fail("friction", "must be in [0, 2]");
    spec.contacts.push_back(c);
  });
  each_table("tie", [&](Tab& t) {
    TieSpec ts;
    ts.loc = t.loc();
    ts.master_parts = read_part_list(t, "master_parts", spec);
    if (ts.master_parts.empty()) t.fail_at(nullptr, "", "a tie needs 'master_parts'");
    ts.slave_parts = read_part_list(t, "slave_parts", spec);
    ts.slave_node_set = node_set_ref(t, "slave_node_set", spec, false);
    if (ts.slave_parts.empty() == (ts.slave_node_set < 0))
      t.fail_at(nullptr, "", "give exactly one of 'slave_parts' or 'slave_node_set'");
    ts.tolerance = t.quantity("tolerance", units::kLength, 1e-5);
    if (!(ts.tolerance > 0.0)) t.fail("tolerance", "must be positive");
    spec.ties.push_back(ts);
  });
  top.finish();
  return spec;
}

SceneSpec parse_text(const std::string& text, const std::string& name,
                     const std::vector<SceneOverride>& overrides) {
  toml::table root = io_detail::parse_toml(text, name);
  std::string record = text;  // the overrides are recorded with the scene's text
  for (const SceneOverride& o : overrides) {
    std::vector<std::string> path;
    std::stringstream ks(o.key);
    for (std::string part; std::getline(ks, part, '.');) path.push_back(part);
    if (path.empty() || std::any_of(path.begin(), path.end(), [](const std::string& p) {
          return p.empty();
        }))
      throw InputError(name + ": error: --set '" + o.key + "': expected a dotted key such as "
                              "thorax.resolution");
    toml::table* t = &root;
    for (std::size_t i = 0; i + 1 < path.size(); ++i) {
      toml::node* n = t->get(path[i]);
      if (!n) n = &t->insert_or_assign(path[i], toml::table{}).first->second;
      t = n->as_table();
      if (!t)
        throw InputError(name + ": error: --set '" + o.key + "': '" + path[i] +
                         "' is not a table");
    }
    // a TOML value (number, boolean, "string", [array]), or else the text as a string
    bool parsed = false;
    try {
      const toml::table v = toml::parse("v = " + o.value);
      if (const toml::node* n = v.get("v")) {
        t->insert_or_assign(path.back(), *n);
        parsed = true;
      }
    } catch (const toml::parse_error&) {
    }
    if (!parsed) t->insert_or_assign(path.back(), o.value);
    record += "\n# --set " + o.key + " = " + o.value;
  }
  return read_table(root, name, overrides.empty() ? text : record + "\n");
}

}  // namespace

SceneSpec read_scene_file(const std::string& path, const std::vector<SceneOverride>& overrides) {
  // a directory opens as a stream but reads as empty text ("missing [run]" would mislead)
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw InputError(path + ": error: is a directory, not a scene file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": error: cannot open the scene file (missing or unreadable)");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path + ": error: cannot read the scene file");
  return parse_text(ss.str(), path, overrides);
}

SceneSpec read_scene_string(const std::string& text, const std::string& name,
                            const std::vector<SceneOverride>& overrides) {
  return parse_text(text, name, overrides);
}

}  // namespace blunt
