#include "io/checkpoint.hpp"

#include <algorithm>
#include <limits>
#include <array>
#include <cstdio>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/error.hpp"
#include "io/h5.hpp"

namespace blunt {

namespace {

using h5::Group;

constexpr const char* kSchema = "blunt.checkpoint";

// The ParticleStore arrays in the order of ParticleStore::double_arrays().
constexpr std::array<const char*, ParticleStore::kNumDoubleArrays> kParticleArrays = {
    "x",    "y", "z", "vx",  "vy",  "vz",  "fx",  "fy",  "fz",  "mass", "rho", "rho0",
    "drho", "h", "p", "sxx", "syy", "szz", "sxy", "syz", "szx", "e",    "de"};
constexpr std::array<const char*, 6> kVoigt = {"xx", "yy", "zz", "xy", "yz", "zx"};

std::string numbered(std::size_t k) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%04zu", k);
  return buf;
}

// ---- writing --------------------------------------------------------------------------------

template <class T, class A>
void put(const Group& g, const std::string& name, const std::vector<T, A>& v) {
  g.write<T>(name, std::span<const T>(v.data(), v.size()));
}

template <class T, std::size_t N>
void put(const Group& g, const std::string& name, const std::array<T, N>& v) {
  g.write<T>(name, std::span<const T>(v.data(), N));
}

// The node store's fields, one dataset per component, named as the NodeStore member.
template <class Store>
auto node_arrays(Store& n) {
  return std::array{std::pair{"x", &n.x},       std::pair{"y", &n.y},
                    std::pair{"z", &n.z},       std::pair{"x0", &n.x0},
                    std::pair{"y0", &n.y0},     std::pair{"z0", &n.z0},
                    std::pair{"vx", &n.vx},     std::pair{"vy", &n.vy},
                    std::pair{"vz", &n.vz},     std::pair{"fx", &n.fx},
                    std::pair{"fy", &n.fy},     std::pair{"fz", &n.fz},
                    std::pair{"mass", &n.mass}, std::pair{"inv_mass", &n.inv_mass},
                    std::pair{"vpx", &n.vpx},   std::pair{"vpy", &n.vpy},
                    std::pair{"vpz", &n.vpz},   std::pair{"rx", &n.rx},
                    std::pair{"ry", &n.ry},     std::pair{"rz", &n.rz},
                    std::pair{"fcx", &n.fcx},   std::pair{"fcy", &n.fcy},
                    std::pair{"fcz", &n.fcz}};
}

template <class G>
auto hex_arrays(G& g) {
  std::vector<std::pair<std::string, decltype(&g.e_int)>> a;
  for (std::size_t k = 0; k < 6; ++k) a.emplace_back(std::string("sig_") + kVoigt[k], &g.sig[k]);
  for (std::size_t k = 0; k < 12; ++k)
    a.emplace_back("hgs_" + std::string(k < 10 ? "0" : "") + std::to_string(k), &g.hgs[k]);
  a.emplace_back("e_int", &g.e_int);
  a.emplace_back("e_hg", &g.e_hg);
  a.emplace_back("mass", &g.mass);
  a.emplace_back("vol", &g.vol);
  a.emplace_back("vol0", &g.vol0);
  a.emplace_back("mat_state", &g.mat_state);
  return a;
}

template <class G>
auto shell_arrays(G& g) {
  return std::array{std::pair{"state", &g.state}, std::pair{"e_int", &g.e_int},
                    std::pair{"e_hg", &g.e_hg},   std::pair{"mass", &g.mass},
                    std::pair{"area", &g.area},   std::pair{"area0", &g.area0}};
}

template <class R>
auto rotation_arrays(R& r) {
  return std::array{std::pair{"wx", &r.wx}, std::pair{"wy", &r.wy}, std::pair{"wz", &r.wz},
                    std::pair{"mx", &r.mx}, std::pair{"my", &r.my}, std::pair{"mz", &r.mz},
                    std::pair{"inertia", &r.inertia}, std::pair{"inv_inertia", &r.inv_inertia}};
}

// A new group for an element group (hexahedra or shells): its attributes, ids, connectivity.
template <class G>
Group element_group(const Group& f, const std::string& path, const Model& m, const G& g,
                    int state_count) {
  Group out = f.create_group(path);
  out.set_attr("part", g.part);
  out.set_attr("part_name", m.registry.parts[static_cast<std::size_t>(g.part)].name);
  out.set_attr("num_elem", static_cast<std::int64_t>(g.num_elem));
  out.set_attr("num_pad", static_cast<std::int64_t>(g.num_pad));
  out.set_attr("state_count", state_count);
  put(out, "ext_id", g.ext_id);
  for (std::size_t k = 0; k < g.conn.size(); ++k) put(out, "conn_" + std::to_string(k), g.conn[k]);
  return out;
}

void write_solver_state(const Group& g, const SolverState& s) {
  g.set_attr("time", s.t);
  g.set_attr("dt_prev", s.dt_prev);
  g.set_attr("dt_next", s.dt_next);
  g.set_attr("dt_stable", s.dt_stable);
  g.set_attr("dt_part", s.dt_part);
  g.set_attr("cycle", s.cycle);
  g.set_attr("started", static_cast<int>(s.started));
  g.set_attr("last_step", static_cast<int>(s.last_step));
  g.set_attr("w_acc", s.w_acc);
  g.set_attr("w_n", s.w_n);
  g.set_attr("kinetic_n", s.kinetic_n);
  g.set_attr("have_e0", static_cast<int>(s.have_e0));
  g.set_attr("e0", s.e0);
  g.set_attr("wc_acc", s.wc_acc);
  g.set_attr("wc_n", s.wc_n);
  g.set_attr("wc_before", s.wc_before);
  g.set_attr("dt_contact", s.dt_contact);
  g.set_attr("contact_dt_factor", s.contact_dt_factor);
  g.set_attr("contact_active", static_cast<std::int64_t>(s.contact_active));
  g.set_attr("contact_pen", s.contact_pen);
  put(g, "contact_nodes", s.contact_nodes);
}

void write_sph_state(const Group& g, const SphState& s) {
  for (std::size_t k = 0; k < 6; ++k) put(g, std::string("rs_") + kVoigt[k], s.rs_prev[k]);
  put(g, "list_x", s.list_ref[0]);
  put(g, "list_y", s.list_ref[1]);
  put(g, "list_z", s.list_ref[2]);
  std::vector<std::int32_t> image, source;
  std::vector<double> shift;
  for (const SphImage& im : s.images) {
    image.push_back(im.image);
    source.push_back(im.source);
    shift.insert(shift.end(), im.shift.begin(), im.shift.end());
  }
  put(g, "image", image);
  put(g, "image_source", source);
  put(g, "image_shift", shift);
  std::vector<double> mv;
  for (const auto& v : s.material_velocity) mv.insert(mv.end(), v.begin(), v.end());
  put(g, "material_velocity", mv);
  g.set_attr("cycle", s.cycle);
  g.set_attr("cycles_run", s.cycles_run);
  g.set_attr("permutations", s.permutations);
  g.set_attr("dt_particle", s.dt_particle);
  g.set_attr("time", s.time);
  g.set_attr("dt_stable", s.dt_stable);
  g.set_attr("kinetic_n", s.kinetic_n);
  g.set_attr("w_acc", s.w_acc);
  g.set_attr("w_n", s.w_n);
  // subcycling (SphOptions::subcycles): empty datasets when every cycle evaluates
  put(g, "held_fx", s.held[0]);
  put(g, "held_fy", s.held[1]);
  put(g, "held_fz", s.held[2]);
  g.set_attr("subcycle_time", s.sub_time);
  g.set_attr("subcycle_count", s.sub_count);
  put(g, "prev_held_fx", s.prev_held[0]);
  put(g, "prev_held_fy", s.prev_held[1]);
  put(g, "prev_held_fz", s.prev_held[2]);
  g.set_attr("subcycle_interval", s.sub_interval);
}

std::string joined_columns(const HistoryRecorder& h) {
  std::string s;
  for (const HistoryColumn& c : h.columns()) s += c.name + "\n";
  return s;
}

// ---- reading --------------------------------------------------------------------------------

struct Reader {
  std::string file;

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(file + ": error: " + what);
  }
  // A dataset of exactly v.size() values into v.
  template <class T, class A>
  void get(const Group& g, const std::string& name, std::vector<T, A>& v) const {
    const h5::Dataset d = g.open_dataset(name);
    const std::size_t n = d.shape().size();
    if (n != v.size())
      fail(g.path() + "/" + name + " holds " + std::to_string(n) + " values where the model has " +
           std::to_string(v.size()) + ": the checkpoint is of another model");
    d.read_into<T>(std::span<T>(v.data(), v.size()));
  }
  template <class T, std::size_t N>
  void get(const Group& g, const std::string& name, std::array<T, N>& v) const {
    const h5::Dataset d = g.open_dataset(name);
    if (d.shape().size() != N)
      fail(g.path() + "/" + name + " holds " + std::to_string(d.shape().size()) + " values, not " +
           std::to_string(N));
    d.read_into<T>(std::span<T>(v.data(), N));
  }
  // A dataset of any size (resized to it).
  template <class T, class A>
  void get_any(const Group& g, const std::string& name, std::vector<T, A>& v) const {
    const h5::Dataset d = g.open_dataset(name);
    v.resize(d.shape().size());
    d.read_into<T>(std::span<T>(v.data(), v.size()));
  }
  template <class T>
  std::vector<T> read_any(const Group& g, const std::string& name) const {
    std::vector<T> v;
    get_any(g, name, v);
    return v;
  }
  // The stored values must equal the model's (ids, connectivity: the same model).
  template <class T, class A>
  void expect_equal(const Group& g, const std::string& name, const std::vector<T, A>& v,
                    const std::string& what) const {
    const std::vector<T> r = read_any<T>(g, name);
    if (r.size() != v.size())
      fail(what + ": " + std::to_string(r.size()) + " in the checkpoint, " +
           std::to_string(v.size()) + " in the scene's model");
    for (std::size_t i = 0; i < r.size(); ++i)
      if (r[i] != v[i])
        fail(what + " differ from the scene's model at entry " + std::to_string(i) +
             " (checkpoint " + std::to_string(r[i]) + ", model " + std::to_string(v[i]) + ")");
  }
  void expect_count(const Group& g, const std::string& attr, std::size_t model) const {
    const std::int64_t c = g.attr_int(attr);
    if (c != static_cast<std::int64_t>(model))
      fail(attr + " is " + std::to_string(c) + " in the checkpoint but " + std::to_string(model) +
           " in the scene's model: the checkpoint is of another model");
  }
};

SolverState read_solver_state(const Reader& r, const Group& g) {
  SolverState s;
  s.t = g.attr_double("time");
  s.dt_prev = g.attr_double("dt_prev");
  s.dt_next = g.attr_double("dt_next");
  s.dt_stable = g.attr_double("dt_stable");
  s.dt_part = static_cast<int>(g.attr_int("dt_part"));
  s.cycle = g.attr_int("cycle");
  s.started = g.attr_int("started") != 0;
  s.last_step = g.attr_int("last_step") != 0;
  s.w_acc = g.attr_double("w_acc");
  s.w_n = g.attr_double("w_n");
  s.kinetic_n = g.attr_double("kinetic_n");
  s.have_e0 = g.attr_int("have_e0") != 0;
  s.e0 = g.attr_double("e0");
  s.wc_acc = g.attr_double("wc_acc");
  s.wc_n = g.attr_double("wc_n");
  s.wc_before = g.attr_double("wc_before");
  s.dt_contact = g.attr_double("dt_contact");
  s.contact_dt_factor = g.attr_double("contact_dt_factor");
  s.contact_active = static_cast<std::int32_t>(g.attr_int("contact_active"));
  s.contact_pen = g.attr_double("contact_pen");
  r.get_any(g, "contact_nodes", s.contact_nodes);
  return s;
}

SphState read_sph_state(const Reader& r, const Group& g) {
  SphState s;
  for (std::size_t k = 0; k < 6; ++k) r.get_any(g, std::string("rs_") + kVoigt[k], s.rs_prev[k]);
  r.get_any(g, "list_x", s.list_ref[0]);
  r.get_any(g, "list_y", s.list_ref[1]);
  r.get_any(g, "list_z", s.list_ref[2]);
  const auto image = r.read_any<std::int32_t>(g, "image");
  const auto source = r.read_any<std::int32_t>(g, "image_source");
  const auto shift = r.read_any<double>(g, "image_shift");
  if (source.size() != image.size() || shift.size() != 3 * image.size())
    r.fail("/sph: the image datasets have inconsistent sizes");
  for (std::size_t k = 0; k < image.size(); ++k)
    s.images.push_back({image[k], source[k], {shift[3 * k], shift[3 * k + 1], shift[3 * k + 2]}});
  const auto mv = r.read_any<double>(g, "material_velocity");
  if (mv.size() % 3 != 0) r.fail("/sph/material_velocity: not 3 values per material");
  for (std::size_t k = 0; k < mv.size(); k += 3)
    s.material_velocity.push_back({mv[k], mv[k + 1], mv[k + 2]});
  s.cycle = g.attr_int("cycle");
  s.cycles_run = g.attr_int("cycles_run");
  s.permutations = g.attr_int("permutations");
  s.dt_particle = g.attr_int("dt_particle");
  s.time = g.attr_double("time");
  s.dt_stable = g.attr_double("dt_stable");
  s.kinetic_n = g.attr_double("kinetic_n");
  s.w_acc = g.attr_double("w_acc");
  s.w_n = g.attr_double("w_n");
  // (absent from checkpoints written before subcycling: the run evaluates at its next cycle)
  if (g.exists("held_fx")) {
    r.get_any(g, "held_fx", s.held[0]);
    r.get_any(g, "held_fy", s.held[1]);
    r.get_any(g, "held_fz", s.held[2]);
    s.sub_time = g.attr_double("subcycle_time");
    s.sub_count = g.attr_int("subcycle_count");
    r.get_any(g, "prev_held_fx", s.prev_held[0]);
    r.get_any(g, "prev_held_fy", s.prev_held[1]);
    r.get_any(g, "prev_held_fz", s.prev_held[2]);
    s.sub_interval = g.attr_double("subcycle_interval");
  }
  return s;
}

// The first line where two texts differ (1-based).
int first_different_line(const std::string& a, const std::string& b) {
  int line = 1;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    if (a[i] != b[i]) return line;
    if (a[i] == '\n') ++line;
  }
  return line;
}

}  // namespace

std::string scene_hash(const std::string& text) {
  std::uint64_t h = 14695981039346656037ull;
  for (const char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

void write_checkpoint(const std::string& path, Solver& s, const HistoryRecorder* h,
                      const CheckpointMeta& meta) {
  Model& m = s.model();
  const SolverState st = s.save_state();
  h5::write_atomically(path, [&](h5::File& f) {
    f.set_attr("schema", kSchema);
    f.set_attr("schema_version", kCheckpointSchemaVersion);
    f.set_attr("status", meta.status);
    f.set_attr("time", st.t);
    f.set_attr("cycle", st.cycle);
    f.set_attr("scene_file", meta.scene_file);
    f.set_attr("scene_hash", scene_hash(meta.scene_text));
    f.set_attr("num_nodes", static_cast<std::int64_t>(m.num_nodes()));
    f.set_attr("num_elements", static_cast<std::int64_t>(m.num_elements()));
    f.set_attr("num_groups", static_cast<std::int64_t>(m.groups.size()));
    f.set_attr("num_particles", static_cast<std::int64_t>(m.particles.size()));
    f.set_attr("num_rigid_bodies", static_cast<std::int64_t>(m.rigid_bodies.size()));
    f.set_attr("num_rigid_contacts", static_cast<std::int64_t>(m.contacts.size()));
    f.set_attr("num_surface_contacts", static_cast<std::int64_t>(m.surface_contacts.size()));
    f.set_attr("num_ties", static_cast<std::int64_t>(m.ties.size()));
    f.set_attr("num_shell_groups", static_cast<std::int64_t>(m.shells.size()));
    for (const auto& [k, v] : meta.attrs) f.set_attr(k, v);
    // (a dataset, not an attribute: attributes are limited to 64 KiB, a scene with an inline
    // mesh is not)
    f.write<std::uint8_t>(
        "scene/text",
        std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(meta.scene_text.data()),
                                      meta.scene_text.size()));
    const Group run = f.create_group("run");
    run.set_attr("next_history", meta.next_history);
    run.set_attr("next_checkpoint", meta.next_checkpoint);
    write_solver_state(f.create_group("solver"), st);

    const Group nodes = f.create_group("nodes");
    put(nodes, "ext_id", m.nodes.ext_id);
    put(nodes, "dof_mask", m.nodes.bc);
    for (const auto& [name, a] : node_arrays(m.nodes)) put(nodes, name, *a);

    for (std::size_t gi = 0; gi < m.groups.size(); ++gi) {
      const HexGroup& g = m.groups[gi];
      const Group hg = element_group(f, "hex/" + numbered(gi), m, g, g.state_count);
      for (const auto& [name, a] : hex_arrays(g)) put(hg, name, *a);
    }

    for (std::size_t gi = 0; gi < m.shells.size(); ++gi) {
      const ShellGroup& g = m.shells[gi];
      const Group sg = element_group(f, "shell/" + numbered(gi), m, g, g.control.layout.count);
      for (const auto& [name, a] : shell_arrays(g)) put(sg, name, *a);
    }
    if (m.rot.size() > 0) {
      const Group rg = f.create_group("rotations");
      put(rg, "node", m.rot.node);
      put(rg, "fixed", m.rot.fixed);
      for (const auto& [name, a] : rotation_arrays(m.rot)) put(rg, name, *a);
    }

    if (m.particles.size() > 0) {
      ParticleStore& ps = m.particles;
      const Group pg = f.create_group("particles");
      put(pg, "ext_id", ps.ext_id);
      put(pg, "material", ps.material);
      const auto arrays = ps.double_arrays();
      for (std::size_t k = 0; k < arrays.size(); ++k) put(pg, kParticleArrays[k], *arrays[k]);
      put(pg, "pcx", m.pcx);
      put(pg, "pcy", m.pcy);
      put(pg, "pcz", m.pcz);
      if (s.sph()) write_sph_state(f.create_group("sph"), s.sph()->save_state());
    }

    for (std::size_t b = 0; b < m.rigid_bodies.size(); ++b) {
      const RigidBody& rb = m.rigid_bodies[b];
      const Group g = f.create_group("rigid/" + numbered(b));
      g.set_attr("name", rb.name);
      put(g, "x", rb.x);
      put(g, "v", rb.v);
      put(g, "force", rb.force);
      put(g, "accel", rb.accel);
      put(g, "rot", rb.rot);
      put(g, "omega", rb.omega);
      put(g, "ang_mom", rb.ang_mom);
      put(g, "torque", rb.torque);
    }
    for (std::size_t c = 0; c < m.contacts.size(); ++c) {
      const RigidContact& rc = m.contacts[c];
      const Group g = f.create_group("contact/rigid/" + numbered(c));
      g.set_attr("name", rc.name);
      put(g, "nodes", rc.nodes);
      put(g, "ft", rc.ft);
    }
    for (std::size_t c = 0; c < m.surface_contacts.size(); ++c) {
      const SurfaceContact& sc = m.surface_contacts[c];
      const Group g = f.create_group("contact/surface/" + numbered(c));
      g.set_attr("name", sc.name);
      g.set_attr("margin", sc.margin);
      g.set_attr("master_mass", sc.master_mass);
      g.set_attr("searches", sc.searches);
      put(g, "slaves", sc.slaves);
      put(g, "ft", sc.ft);
      put(g, "hit", sc.hit);
      put(g, "hit_w", sc.hit_w);
      put(g, "hit_f", sc.hit_f);
      put(g, "hit_pen", sc.hit_pen);
      put(g, "hit_pen0", sc.hit_pen0);
      put(g, "cand_ptr", sc.cand_ptr);
      put(g, "cand", sc.cand);
      put(g, "active", sc.active);
      put(g, "involved", sc.involved);
      put(g, "ref", sc.ref);
      put(g, "slave_ref", sc.slave_ref);
      put(g, "k_element", sc.k_element);
    }
    for (std::size_t t = 0; t < m.ties.size(); ++t) {
      const TiedInterface& ti = m.ties[t];
      const Group g = f.create_group("ties/" + numbered(t));
      g.set_attr("name", ti.name);
      put(g, "slaves", ti.slaves);
      std::vector<double> w;
      for (const auto& a : ti.weights) w.insert(w.end(), a.begin(), a.end());
      put(g, "weights", w);
    }

    if (h) {
      const Group hg = f.create_group("history");
      hg.set_attr("columns", joined_columns(*h));
      hg.set_attr("num_rows", static_cast<std::int64_t>(h->num_rows()));
      hg.write<double>("data", std::span<const double>(h->data()), h->num_rows(),
                       std::max<std::size_t>(h->columns().size(), 1));
    }
  });
}

CheckpointMeta read_checkpoint(const std::string& path, Solver& s, HistoryRecorder* h,
                               const std::string& scene_text) {
  const Reader r{path};
  const h5::File f = h5::File::open(path);
  if (!f.has_attr("schema") || f.attr_string("schema") != kSchema)
    r.fail("not a blunt checkpoint (no schema attribute \"" + std::string(kSchema) + "\")");
  const std::int64_t version = f.attr_int("schema_version");
  if (version != kCheckpointSchemaVersion)
    r.fail("checkpoint schema version " + std::to_string(version) + "; this blunt reads version " +
           std::to_string(kCheckpointSchemaVersion));
  CheckpointMeta meta;
  meta.status = f.attr_string("status");
  if (meta.status != "ok")
    r.fail("the checkpoint holds the state a run failed in (" + meta.status +
           "): it is for inspection and cannot be restarted");
  meta.scene_file = f.attr_string("scene_file");
  {
    const auto bytes = r.read_any<std::uint8_t>(f, "scene/text");
    meta.scene_text.assign(bytes.begin(), bytes.end());
  }
  if (meta.scene_text != scene_text)
    r.fail("the checkpoint was written for another scene (" +
           (meta.scene_file.empty() ? std::string("?") : meta.scene_file) + ", hash " +
           scene_hash(meta.scene_text) + "; this scene's hash " + scene_hash(scene_text) +
           ", first difference on line " +
           std::to_string(first_different_line(meta.scene_text, scene_text)) +
           "): a restart needs the identical scene file");

  Model& m = s.model();
  r.expect_count(f, "num_nodes", m.num_nodes());
  r.expect_count(f, "num_elements", m.num_elements());
  r.expect_count(f, "num_groups", m.groups.size());
  r.expect_count(f, "num_particles", m.particles.size());
  r.expect_count(f, "num_rigid_bodies", m.rigid_bodies.size());
  r.expect_count(f, "num_rigid_contacts", m.contacts.size());
  r.expect_count(f, "num_surface_contacts", m.surface_contacts.size());
  r.expect_count(f, "num_ties", m.ties.size());
  if (!m.shells.empty() || f.has_attr("num_shell_groups"))  // (checkpoints before shells)
    r.expect_count(f, "num_shell_groups", m.shells.size());
  const Group nodes = f.open_group("nodes");
  r.expect_equal(nodes, "ext_id", m.nodes.ext_id, "node ids");
  // an element group (hexahedra or shells) of the same part, state size, ids and connectivity
  auto open_checked = [&](const std::string& group, const std::string& what, std::size_t gi,
                          int part_index, std::size_t state_count, const auto& ids,
                          const auto& conn, const std::string& ids_what) {
    Group g = f.open_group(group);
    const std::string part = m.registry.parts[static_cast<std::size_t>(part_index)].name;
    if (g.attr_string("part_name") != part)
      r.fail(what + " group " + std::to_string(gi) + " is of part '" + g.attr_string("part_name") +
             "' in the checkpoint, '" + part + "' in the scene's model");
    r.expect_count(g, "state_count", state_count);
    r.expect_equal(g, "ext_id", ids, ids_what + " of part '" + part + "'");
    for (std::size_t k = 0; k < conn.size(); ++k)
      r.expect_equal(g, "conn_" + std::to_string(k), conn[k],
                     "connectivity of part '" + part + "'");
    return g;
  };
  std::vector<Group> hex, shell;
  for (std::size_t gi = 0; gi < m.groups.size(); ++gi) {
    const HexGroup& g = m.groups[gi];
    hex.push_back(open_checked("hex/" + numbered(gi), "element", gi, g.part,
                               static_cast<std::size_t>(g.state_count), g.ext_id, g.conn,
                               "element ids"));
  }
  for (std::size_t gi = 0; gi < m.shells.size(); ++gi) {
    const ShellGroup& g = m.shells[gi];
    shell.push_back(open_checked("shell/" + numbered(gi), "shell", gi, g.part,
                                 static_cast<std::size_t>(g.control.layout.count), g.ext_id, g.conn,
                                 "shell ids"));
  }
  if (m.rot.size() > 0)
    r.expect_equal(f.open_group("rotations"), "node", m.rot.node, "rotational dofs' nodes");
  if (m.particles.size() > 0) {  // the same particles, possibly in another order (cell sort)
    auto a = r.read_any<std::int64_t>(f.open_group("particles"), "ext_id");
    auto b = m.particles.ext_id;
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    if (a != b) r.fail("particle ids differ from the scene's model");
  }
  for (std::size_t c = 0; c < m.contacts.size(); ++c)
    r.expect_equal(f.open_group("contact/rigid/" + numbered(c)), "nodes", m.contacts[c].nodes,
                   "slave nodes of contact '" + m.contacts[c].name + "'");
  for (std::size_t c = 0; c < m.surface_contacts.size(); ++c)
    r.expect_equal(f.open_group("contact/surface/" + numbered(c)), "slaves",
                   m.surface_contacts[c].slaves,
                   "slaves of contact '" + m.surface_contacts[c].name + "'");
  for (std::size_t t = 0; t < m.ties.size(); ++t) {
    const Group g = f.open_group("ties/" + numbered(t));
    r.expect_equal(g, "slaves", m.ties[t].slaves, "slaves of tie '" + m.ties[t].name + "'");
    std::vector<double> w;
    for (const auto& a : m.ties[t].weights) w.insert(w.end(), a.begin(), a.end());
    r.expect_equal(g, "weights", w, "weights of tie '" + m.ties[t].name + "'");
  }
  if (h) {
    if (!f.exists("history")) r.fail("the checkpoint has no histories");
    const Group hg = f.open_group("history");
    if (hg.attr_string("columns") != joined_columns(*h))
      r.fail("the history columns differ from the scene's");
  }

  // the same model: load the state
  meta.next_history = f.open_group("run").attr_double("next_history");
  meta.next_checkpoint = f.open_group("run").attr_double("next_checkpoint");
  r.get(nodes, "dof_mask", m.nodes.bc);
  for (const auto& [name, a] : node_arrays(m.nodes)) r.get(nodes, name, *a);
  for (std::size_t gi = 0; gi < m.groups.size(); ++gi)
    for (const auto& [name, a] : hex_arrays(m.groups[gi])) r.get(hex[gi], name, *a);
  for (std::size_t gi = 0; gi < m.shells.size(); ++gi)
    for (const auto& [name, a] : shell_arrays(m.shells[gi])) r.get(shell[gi], name, *a);
  if (m.rot.size() > 0) {
    const Group rg = f.open_group("rotations");
    r.get(rg, "fixed", m.rot.fixed);
    for (const auto& [name, a] : rotation_arrays(m.rot)) r.get(rg, name, *a);
  }
  if (m.particles.size() > 0) {
    ParticleStore& ps = m.particles;
    const Group pg = f.open_group("particles");
    r.get(pg, "ext_id", ps.ext_id);
    r.get(pg, "material", ps.material);
    const auto arrays = ps.double_arrays();
    for (std::size_t k = 0; k < arrays.size(); ++k) r.get(pg, kParticleArrays[k], *arrays[k]);
    m.pcx.resize(ps.size());
    m.pcy.resize(ps.size());
    m.pcz.resize(ps.size());
    r.get(pg, "pcx", m.pcx);
    r.get(pg, "pcy", m.pcy);
    r.get(pg, "pcz", m.pcz);
    if (s.sph()) s.sph()->restore_state(s.executor(), read_sph_state(r, f.open_group("sph")));
  }
  for (std::size_t b = 0; b < m.rigid_bodies.size(); ++b) {
    RigidBody& rb = m.rigid_bodies[b];
    const Group g = f.open_group("rigid/" + numbered(b));
    r.get(g, "x", rb.x);
    r.get(g, "v", rb.v);
    r.get(g, "force", rb.force);
    r.get(g, "accel", rb.accel);
    r.get(g, "rot", rb.rot);
    r.get(g, "omega", rb.omega);
    r.get(g, "ang_mom", rb.ang_mom);
    r.get(g, "torque", rb.torque);
  }
  for (std::size_t c = 0; c < m.contacts.size(); ++c) {
    RigidContact& rc = m.contacts[c];
    r.get_any(f.open_group("contact/rigid/" + numbered(c)), "ft", rc.ft);
    if (!rc.ft.empty() && rc.ft.size() != 3 * rc.nodes.size())
      r.fail("the friction state of contact '" + rc.name + "' is inconsistent");
  }
  for (std::size_t c = 0; c < m.surface_contacts.size(); ++c) {
    SurfaceContact& sc = m.surface_contacts[c];
    const Group g = f.open_group("contact/surface/" + numbered(c));
    sc.margin = g.attr_double("margin");
    sc.master_mass = g.attr_double("master_mass");
    sc.searches = g.attr_int("searches");
    r.get_any(g, "ft", sc.ft);
    r.get_any(g, "hit", sc.hit);
    r.get_any(g, "hit_w", sc.hit_w);
    r.get_any(g, "hit_f", sc.hit_f);
    r.get_any(g, "hit_pen", sc.hit_pen);
    r.get_any(g, "hit_pen0", sc.hit_pen0);
    r.get_any(g, "cand_ptr", sc.cand_ptr);
    r.get_any(g, "cand", sc.cand);
    sc.cand_segs_stale = true;  // the candidate planes are rebuilt from these candidates
    // the nodes' displacement since that search is unknown here: the exact check decides
    sc.drift = std::numeric_limits<double>::infinity();
    r.get_any(g, "active", sc.active);
    r.get_any(g, "involved", sc.involved);
    r.get_any(g, "ref", sc.ref);
    r.get_any(g, "slave_ref", sc.slave_ref);
    r.get_any(g, "k_element", sc.k_element);
    const std::size_t ns = sc.slaves.size();
    const auto nn = static_cast<std::int32_t>(m.num_nodes());
    bool ok = sc.hit.size() == ns && sc.hit_w.size() == 4 * ns && sc.hit_f.size() == 3 * ns &&
              sc.hit_pen.size() == ns && sc.hit_pen0.size() == ns && sc.cand_ptr.size() == ns + 1 &&
              sc.ref.size() == 3 * sc.involved.size() &&
              sc.slave_ref.size() == (sc.particle_slaves ? 3 * ns : 0) &&
              (sc.ft.empty() || sc.ft.size() == 3 * ns) &&
              static_cast<std::size_t>(sc.cand_ptr.back()) == sc.cand.size();
    for (std::size_t k = 0; ok && k < ns; ++k) ok = sc.cand_ptr[k] <= sc.cand_ptr[k + 1];
    ok = ok && sc.cand_ptr[0] == 0;
    for (std::int32_t a : sc.active) ok = ok && a >= 0 && static_cast<std::size_t>(a) < ns;
    for (std::int32_t j : sc.involved) ok = ok && j >= 0 && j < nn;
    for (std::int32_t q : sc.cand)
      ok = ok && q >= 0 && static_cast<std::size_t>(q) < sc.segments.size();
    for (std::int32_t q : sc.hit)
      ok = ok && q >= -1 && q < static_cast<std::int32_t>(sc.segments.size());
    if (!ok) r.fail("the search state of contact '" + sc.name + "' is inconsistent");
  }
  try {
    s.restore_state(read_solver_state(r, f.open_group("solver")));
  } catch (const std::invalid_argument& e) {
    r.fail(e.what());
  }
  if (h) {
    const Group hg = f.open_group("history");
    const std::size_t cols = std::max<std::size_t>(h->columns().size(), 1);
    std::vector<double> data = hg.open_dataset("data").read2<double>(h5::kAny, cols);
    h->restore_rows(std::move(data));
  }
  return meta;
}

}  // namespace blunt
