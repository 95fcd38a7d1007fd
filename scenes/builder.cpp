#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <tuple>
#include <type_traits>

#include "engine/contact.hpp"
#include "engine/error.hpp"
#include "engine/rigid.hpp"
#include "scenes/block.hpp"
#include "scenes/particle_fill.hpp"
#include "scenes/scene_spec.hpp"
#include "scenes/shapes.hpp"

namespace blunt {

std::string SourceLoc::str() const {
  std::ostringstream s;
  s << file << ":" << line << ": error: " << key;
  return s.str();
}

std::vector<std::int32_t> add_block(ModelBuilder& b, int part, const std::array<double, 3>& origin,
                                    const std::array<double, 3>& size,
                                    const std::array<int, 3>& div) {
  std::array<std::vector<double>, 3> lines;
  for (std::size_t d = 0; d < 3; ++d)
    for (int i = 0; i <= div[d]; ++i) lines[d].push_back(origin[d] + size[d] * i / div[d]);
  return add_block_lines(b, part, lines[0], lines[1], lines[2]);
}

std::vector<std::int32_t> add_block_lines(ModelBuilder& b, int part, const std::vector<double>& xs,
                                          const std::vector<double>& ys,
                                          const std::vector<double>& zs) {
  const int nx = static_cast<int>(xs.size()), ny = static_cast<int>(ys.size()),
            nz = static_cast<int>(zs.size());
  std::vector<std::int32_t> ids;
  ids.reserve(xs.size() * ys.size() * zs.size());
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        ids.push_back(b.add_node(xs[static_cast<std::size_t>(i)], ys[static_cast<std::size_t>(j)],
                                 zs[static_cast<std::size_t>(k)]));
  auto id = [&](int i, int j, int k) {
    return ids[static_cast<std::size_t>(i + nx * (j + ny * k))];
  };
  for (int k = 0; k + 1 < nz; ++k)
    for (int j = 0; j + 1 < ny; ++j)
      for (int i = 0; i + 1 < nx; ++i)
        b.add_hex(part, {id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k),
                         id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1),
                         id(i, j + 1, k + 1)});
  return ids;
}

std::vector<double> graded_lines(double from, double to, double first, double ratio) {
  std::vector<double> out{from};
  const double dir = to > from ? 1.0 : -1.0, len = std::abs(to - from);
  double h = first, x = 0.0;
  while (x + h < len * (1.0 - 1e-9)) {
    // the last cell takes what is left unless that would be less than half a cell
    if (len - (x + h) < 0.5 * h * ratio) break;
    x += h;
    out.push_back(from + dir * x);
    h *= ratio;
  }
  out.push_back(to);
  if (dir < 0.0) std::reverse(out.begin(), out.end());
  return out;
}

Model make_block_model(const std::array<int, 3>& divisions, const std::array<double, 3>& size,
                       const ElasticParams& mat, const HexControl& control) {
  ModelBuilder b;
  const int p = b.add_part("block", "elastic", mat, control);
  add_block(b, p, {0.0, 0.0, 0.0}, size, divisions);
  return b.build();
}

namespace {

[[noreturn]] void fail(const SourceLoc& loc, const std::string& msg) {
  throw InputError(loc.str() + ": " + msg);
}

std::vector<std::int32_t> nodes_of_parts(const Model& m, const std::vector<int>& parts) {
  std::vector<std::int32_t> out;
  if (parts.empty()) {
    out.resize(m.num_nodes());
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = static_cast<std::int32_t>(i);
    return out;
  }
  for (int p : parts) {
    const auto& pn = m.registry.parts[static_cast<std::size_t>(p)].nodes;
    out.insert(out.end(), pn.begin(), pn.end());
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

bool in_box(const BoxSpec& b, double x, double y, double z) {
  return x >= b.min[0] && x <= b.max[0] && y >= b.min[1] && y <= b.max[1] && z >= b.min[2] &&
         z <= b.max[2];
}

NodeSet select_nodes(const Model& m, const NodeSetSpec& s,
                     const std::map<std::int64_t, std::int32_t>& id_map) {
  NodeSet ns;
  ns.name = s.name;
  const NodeStore& n = m.nodes;
  const std::vector<std::int32_t> cand = nodes_of_parts(m, s.parts);
  switch (s.select) {
    case NodeSetSpec::Select::All:
      ns.nodes = cand;
      break;
    case NodeSetSpec::Select::Box:
      for (std::int32_t i : cand) {
        const auto u = static_cast<std::size_t>(i);
        if (in_box(s.box, n.x0[u], n.y0[u], n.z0[u])) ns.nodes.push_back(i);
      }
      break;
    case NodeSetSpec::Select::Face: {
      const AlignedVector<double>* c[3] = {&n.x0, &n.y0, &n.z0};
      const AlignedVector<double>& a = *c[s.face_axis];
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (std::int32_t i : cand) {
        lo = std::min(lo, a[static_cast<std::size_t>(i)]);
        hi = std::max(hi, a[static_cast<std::size_t>(i)]);
      }
      const double tol = s.tolerance > 0.0 ? s.tolerance : 1e-6 * std::max(hi - lo, 1e-30);
      const double target = s.face_max ? hi : lo;
      for (std::int32_t i : cand)
        if (std::abs(a[static_cast<std::size_t>(i)] - target) <= tol) ns.nodes.push_back(i);
      break;
    }
    case NodeSetSpec::Select::Ids:
      for (std::int64_t id : s.ids) {
        const auto it = id_map.find(id);
        if (it == id_map.end()) fail(s.loc, "node id " + std::to_string(id) + " does not exist");
        ns.nodes.push_back(it->second);
      }
      std::sort(ns.nodes.begin(), ns.nodes.end());
      ns.nodes.erase(std::unique(ns.nodes.begin(), ns.nodes.end()), ns.nodes.end());
      break;
  }
  if (ns.nodes.empty()) fail(s.loc, "node set '" + s.name + "' selects no node");
  return ns;
}

// Whether element e (connectivity conn) of a set's parts has its centroid in the set's box (or
// the set has no box).
template <std::size_t N>
bool centroid_selected(const Model& m, const ElementSetSpec& s,
                       const std::array<AlignedVector<std::int32_t>, N>& conn, std::size_t e) {
  if (!s.box) return true;
  double c[3] = {0, 0, 0};
  for (std::size_t k = 0; k < N; ++k) {
    const auto n = static_cast<std::size_t>(conn[k][e]);
    c[0] += m.nodes.x0[n] / static_cast<double>(N);
    c[1] += m.nodes.y0[n] / static_cast<double>(N);
    c[2] += m.nodes.z0[n] / static_cast<double>(N);
  }
  return in_box(*s.box, c[0], c[1], c[2]);
}

ElementSet select_elements(const Model& m, const ElementSetSpec& s) {
  ElementSet es;
  es.name = s.name;
  const auto selected_part = [&](int part) {
    return s.parts.empty() || std::find(s.parts.begin(), s.parts.end(), part) != s.parts.end();
  };
  for (std::size_t gi = 0; gi < m.groups.size(); ++gi) {
    const HexGroup& g = m.groups[gi];
    if (!selected_part(g.part)) continue;
    for (std::size_t e = 0; e < g.num_elem; ++e)
      if (centroid_selected(m, s, g.conn, e))
        es.elems.push_back({static_cast<int>(gi), static_cast<std::int32_t>(e)});
  }
  // shells (ElementRef group -1 - shell group)
  for (std::size_t si = 0; si < m.shells.size(); ++si) {
    const ShellGroup& g = m.shells[si];
    if (!selected_part(g.part)) continue;
    for (std::size_t e = 0; e < g.num_elem; ++e)
      if (centroid_selected(m, s, g.conn, e))
        es.elems.push_back({-1 - static_cast<int>(si), static_cast<std::int32_t>(e)});
  }
  if (es.elems.empty()) fail(s.loc, "element set '" + s.name + "' selects no element");
  return es;
}

void field_at(const VelocityField& f, double x, double y, double z, double v[3]) {
  const double d[3] = {x - f.origin[0], y - f.origin[1], z - f.origin[2]};
  for (int i = 0; i < 3; ++i)
    v[i] = f.velocity[static_cast<std::size_t>(i)] +
           f.gradient[static_cast<std::size_t>(i)][0] * d[0] +
           f.gradient[static_cast<std::size_t>(i)][1] * d[1] +
           f.gradient[static_cast<std::size_t>(i)][2] * d[2];
}

}  // namespace

namespace {
using NodeMoves = std::map<std::int32_t, std::array<double, 3>>;

BuiltScene build_scene_moved(const SceneSpec& spec, const NodeMoves& moves) {
  ModelBuilder b;
  std::map<std::int64_t, std::int32_t> id_map;  // explicit-mesh node ids
  for (const PartSpec& ps : spec.parts) {
    const MaterialSpec& ms = spec.materials[static_cast<std::size_t>(ps.material)];
    int p = -1;
    if (ps.shell) {  // a shell part (kernels/shell4.hpp): plate, skin or mesh (below)
      ShellControl sc;
      sc.thickness = ps.shell->thickness;
      sc.nip = ps.shell->points;
      sc.fail_points = ps.shell->failure_points;  // 0: a majority
      if (ps.hourglass) sc.hourglass = *ps.hourglass;  // else the shells' default
      p = b.add_shell_part(ps.name, ms.name, ms.params, sc);
      if (ps.shell->plate) {
        const PlateSpec& pl = *ps.shell->plate;
        add_plate(b, p, pl.origin, pl.edge1, pl.edge2, pl.divisions[0], pl.divisions[1]);
      } else if (ps.shell->skin_of >= 0) {
        if (add_skin(b, p, ps.shell->skin_of) == 0) fail(ps.loc, "the skin has no faces");
      }
    } else {
      HexControl ctl;
      ctl.hourglass = ps.hourglass ? *ps.hourglass : default_hourglass(ms.params);
      ctl.bulk = ps.bulk;
      p = b.add_part(ps.name, ms.name, ms.params, ctl);
    }
    {
      if (ps.block) {
        const BlockSpec& bs = *ps.block;
        if (bs.first_cell[0] > 0.0) {
          std::array<std::vector<double>, 3> lines;
          for (std::size_t d = 0; d < 3; ++d) {
            const double lo = bs.origin[d], hi = bs.origin[d] + bs.size[d];
            lines[d] = bs.from_max[d] ? graded_lines(hi, lo, bs.first_cell[d], bs.growth)
                                      : graded_lines(lo, hi, bs.first_cell[d], bs.growth);
          }
          add_block_lines(b, p, lines[0], lines[1], lines[2]);
        } else {
          add_block(b, p, bs.origin, bs.size, bs.divisions);
        }
      } else if (ps.mesh) {
        const MeshSpec& mesh = *ps.mesh;
        for (std::size_t i = 0; i < mesh.nodes.size(); ++i) {
          const std::int64_t id = mesh.node_ids[i];
          if (id_map.count(id)) fail(ps.loc, "node id " + std::to_string(id) + " is defined twice");
          id_map[id] = b.add_node(mesh.nodes[i][0], mesh.nodes[i][1], mesh.nodes[i][2], id);
        }
        // an element's node ids, resolved through the ids of every mesh so far
        auto resolve = [&](const auto& ids, std::int64_t eid) {
          std::array<std::int32_t, std::tuple_size_v<std::decay_t<decltype(ids)>>> c{};
          for (std::size_t k = 0; k < c.size(); ++k) {
            const auto it = id_map.find(ids[k]);
            if (it == id_map.end())
              fail(ps.loc, "element " + std::to_string(eid) + " refers to node " +
                               std::to_string(ids[k]) + ", which is not defined");
            c[k] = it->second;
          }
          return c;
        };
        for (std::size_t e = 0; e < mesh.hexes.size(); ++e)
          b.add_hex(p, resolve(mesh.hexes[e], mesh.hex_ids[e]), mesh.hex_ids[e]);
        for (std::size_t e = 0; e < mesh.quads.size(); ++e)
          b.add_shell(p, resolve(mesh.quads[e], mesh.quad_ids[e]), mesh.quad_ids[e]);
      }
    }
  }
  for (const RigidSpec& rs : spec.rigid)
    if (rs.part >= 0) b.set_rigid(rs.part);
  for (const auto& [node, d] : moves) b.move_node(node, d[0], d[1], d[2]);
  BuiltScene out;
  try {
    out.model = b.build();
  } catch (const InputError& e) {
    // name the part's declaration (file, line, key) when the message is about one part
    const std::string what = e.what();
    for (const PartSpec& ps : spec.parts)
      if (what.find("part '" + ps.name + "'") != std::string::npos) fail(ps.loc, what);
    throw InputError(spec.file + ": " + what);
  }
  Model& m = out.model;
  for (const NodeSetSpec& s : spec.node_sets)
    m.registry.node_sets.push_back(select_nodes(m, s, id_map));
  for (const ElementSetSpec& s : spec.element_sets)
    m.registry.element_sets.push_back(select_elements(m, s));

  // initial velocities, in declaration order (a later one overrides an earlier one)
  for (const InitialVelocitySpec& iv : spec.initial_velocities) {
    const std::vector<std::int32_t>& nodes =
        iv.part >= 0 ? m.registry.parts[static_cast<std::size_t>(iv.part)].nodes
                     : m.registry.node_sets[static_cast<std::size_t>(iv.node_set)].nodes;
    for (std::int32_t j : nodes) {
      const auto i = static_cast<std::size_t>(j);
      double v[3];
      field_at(iv.field, m.nodes.x0[i], m.nodes.y0[i], m.nodes.z0[i], v);
      m.nodes.vx[i] = v[0];
      m.nodes.vy[i] = v[1];
      m.nodes.vz[i] = v[2];
    }
  }
  // tied interfaces: slaves bonded to the master surfaces, velocities taken from the masters
  for (const TieSpec& ts : spec.ties) {
    const std::vector<std::int32_t> slaves =
        ts.slave_node_set >= 0
            ? m.registry.node_sets[static_cast<std::size_t>(ts.slave_node_set)].nodes
            : exterior_nodes(m, ts.slave_parts);
    double moved = 0.0;
    std::int32_t unmatched = 0;
    TiedInterface t =
        make_tie(m, m.registry.parts[static_cast<std::size_t>(ts.master_parts[0])].name,
                 exterior_segments(m, ts.master_parts), slaves, ts.tolerance, moved, unmatched);
    if (t.slaves.empty())
      fail(ts.loc, "no slave node lies within the tolerance of the masters (tie of '" +
                       m.registry.parts[static_cast<std::size_t>(ts.master_parts[0])].name +
                       "'" + (ts.master_parts.size() > 1 ? ", ..." : "") + ")");
    m.ties.push_back(std::move(t));
  }
  tie_gather(m, false);

  for (const BoundarySpec& bs : spec.boundaries) {
    VelocityBC bc;
    const NodeSet& ns = m.registry.node_sets[static_cast<std::size_t>(bs.node_set)];
    bc.name = ns.name;
    bc.nodes = ns.nodes;
    bc.dofs = bs.dofs;
    bc.rot_dofs = bs.rot_dofs;
    bc.ramp_time = bs.ramp_time;
    for (std::int32_t j : ns.nodes) {
      const auto i = static_cast<std::size_t>(j);
      double v[3] = {0, 0, 0};
      if (!bs.fixed) field_at(bs.field, m.nodes.x0[i], m.nodes.y0[i], m.nodes.z0[i], v);
      bc.vx.push_back(v[0]);
      bc.vy.push_back(v[1]);
      bc.vz.push_back(v[2]);
    }
    m.velocity_bcs.push_back(std::move(bc));
  }
  apply_velocity_bcs(m);

  // rigid bodies and their contacts
  for (const RigidSpec& rs : spec.rigid) {
    if (rs.part >= 0) {  // a rigid part (engine/rigid.hpp)
      RigidBody body;
      try {
        body = make_rigid_part_body(m, rs.part, rs.mass);
      } catch (const InputError& e) {
        fail(rs.loc, e.what());
      }
      body.name = rs.name;
      body.fixed = rs.fixed;
      body.free_dofs = rs.free_dofs;
      body.rotates = rs.rotates;
      set_rigid_velocity(m, body, rs.velocity, rs.omega);
      m.rigid_bodies.push_back(std::move(body));
      continue;
    }
    RigidBody body;
    body.name = rs.name;
    body.shape = rs.shape;
    body.mass = rs.mass;
    body.x = rs.centre;
    body.v = rs.fixed ? std::array<double, 3>{0.0, 0.0, 0.0} : rs.velocity;
    body.fixed = rs.fixed;
    body.free_dofs = rs.free_dofs;
    m.rigid_bodies.push_back(body);
  }
  // SPH particles: one material per particle set, filled on one lattice per set
  if (!spec.particles.empty()) {
    for (std::size_t k = 0; k < spec.particles.size(); ++k) {
      const ParticleSpec& ps = spec.particles[k];
      const MaterialSpec& ms = spec.materials[static_cast<std::size_t>(ps.material)];
      SphMaterial sm = SphMaterial::from_young(ms.density, ms.young, ms.poisson, ps.name);
      if (ps.fluid) sm.shear_modulus = 0.0;
      m.sph_materials.push_back(sm);
      LatticeFill f;
      f.dx = ps.spacing;
      f.density = ms.density;
      f.h_factor = ps.h_factor;
      f.material = static_cast<std::int32_t>(k);
      std::vector<ClosedSurface> holes;
      for (int part : ps.minus_parts) {  // the part's exterior faces as a closed surface
        ClosedSurface hole;
        hole.name = m.registry.parts[static_cast<std::size_t>(part)].name;
        std::map<std::int32_t, std::int32_t> local;
        for (const auto& q : exterior_segments(m, {part})) {
          std::array<std::int32_t, 4> face{};
          for (std::size_t a = 0; a < 4; ++a) {
            auto [it, added] = local.emplace(q[a], static_cast<std::int32_t>(hole.nodes.size()));
            if (added) {
              const auto i = static_cast<std::size_t>(q[a]);
              hole.nodes.push_back({m.nodes.x0[i], m.nodes.y0[i], m.nodes.z0[i]});
            }
            face[a] = it->second;
          }
          hole.faces.push_back(face);
        }
        holes.push_back(std::move(hole));
      }
      const std::size_t first = m.particles.size();
      try {
        if (!ps.points.empty()) {
          add_particles(m.particles, f, ps.points);
        } else if (ps.box) {
          if (holes.empty()) {
            fill_box(m.particles, f, ps.box->min, ps.box->max);
          } else {
            fill_surface(m.particles, f, box_surface(ps.box->min, ps.box->max, ps.name), holes);
          }
        } else {
          if (!holes.empty()) fail(ps.loc, "minus_parts works with a box region only (for now)");
          fill_ellipsoid(m.particles, f, ps.centre, ps.semi_axes);
        }
      } catch (const InputError& e) {
        fail(ps.loc, e.what());
      }
      if (m.particles.size() == first) fail(ps.loc, "the region holds no lattice point");
      for (std::size_t i = first; i < m.particles.size(); ++i) {
        m.particles.vx[i] = ps.velocity[0];
        m.particles.vy[i] = ps.velocity[1];
        m.particles.vz[i] = ps.velocity[2];
      }
    }
    SphOptions& o = m.sph_options;
    o.kernel = spec.sph.kernel == "wendland_c2" ? SphKernel::WendlandC2 : SphKernel::CubicSpline;
    o.alpha = spec.sph.alpha;
    o.beta = spec.sph.beta;
    o.artificial_stress = spec.sph.artificial_stress;
    o.gradient_correction = spec.sph.gradient_correction;
    o.shepard_interval = static_cast<int>(spec.sph.shepard_interval);
    o.cfl = spec.sph.cfl;
    o.subcycles = static_cast<int>(spec.sph.subcycles);
  }
  // the particles of the given sets, and half their lattice spacing (their radius in contact)
  auto particles_of = [&](const std::vector<int>& sets, double& radius) {
    std::vector<std::int32_t> pts;
    radius = 0.0;
    for (std::size_t i = 0; i < m.particles.size(); ++i)
      for (int k : sets)
        if (m.particles.material[i] == k) pts.push_back(static_cast<std::int32_t>(i));
    for (int k : sets)
      radius = std::max(radius, 0.5 * spec.particles[static_cast<std::size_t>(k)].spacing);
    return pts;
  };
  // a surface contact is named by its master parts, "ribs+sternum"
  auto part_names = [&](const std::vector<int>& parts) {
    std::string names;
    for (const int p : parts)
      names += (names.empty() ? "" : "+") + m.registry.parts[static_cast<std::size_t>(p)].name;
    return names;
  };
  // Tie slaves take no part in node-to-segment contact: they carry no mass (theirs is on the
  // masters), and a face holding one is bonded there; in contact with the part it is tied to, a
  // slave pushing such a face pushes itself through the tie (an energy source)
  std::vector<char> tied(m.nodes.size(), 0);
  for (const TiedInterface& t : m.ties)
    for (const std::int32_t j : t.slaves) tied[static_cast<std::size_t>(j)] = 1;
  auto untie = [&](SurfaceContact& c) {
    c.slaves.erase(std::remove_if(c.slaves.begin(), c.slaves.end(),
                                  [&](std::int32_t j) { return tied[static_cast<std::size_t>(j)]; }),
                   c.slaves.end());
    std::vector<std::array<std::int32_t, 4>> segs;
    std::vector<ElementRef> elems;
    std::vector<double> offs;
    for (std::size_t s = 0; s < c.segments.size(); ++s) {
      bool bonded = false;
      for (const std::int32_t j : c.segments[s]) bonded = bonded || tied[static_cast<std::size_t>(j)];
      if (bonded) continue;
      segs.push_back(c.segments[s]);
      if (!c.segment_elements.empty()) elems.push_back(c.segment_elements[s]);
      if (!c.segment_offset.empty()) offs.push_back(c.segment_offset[s]);
    }
    c.segments = std::move(segs);
    c.segment_elements = std::move(elems);
    c.segment_offset = std::move(offs);
  };
  for (const ContactSpec& cs : spec.contacts) {
    // the penalty settings every kind of contact shares (a slave radius adds to the thickness)
    auto penalty_settings = [&cs](auto& c, double radius) {
      c.penalty = cs.penalty;
      c.thickness = cs.thickness + radius;
      c.damping = cs.damping;
      c.friction = cs.friction;
    };
    if (!cs.slave_particles.empty()) {  // particles as slave points with a radius
      double radius = 0.0;
      const std::vector<std::int32_t> pts = particles_of(cs.slave_particles, radius);
      if (!cs.master_parts.empty()) {
        SurfaceContact c;
        c.name = part_names(cs.master_parts);
        c.segments = exterior_segments(m, cs.master_parts, &c.segment_elements, &c.segment_offset);
        c.slaves = pts;
        c.particle_slaves = true;
        penalty_settings(c, radius);
        m.surface_contacts.push_back(std::move(c));
      } else {
        RigidContact c;
        c.body = cs.master;
        c.name = spec.rigid[static_cast<std::size_t>(cs.master)].name;
        c.nodes = pts;
        c.particle_slaves = true;
        penalty_settings(c, radius);
        c.ft.assign(3 * c.nodes.size(), 0.0);
        m.contacts.push_back(std::move(c));
      }
      continue;
    }
    if (!cs.master_parts.empty()) {  // node-to-segment, one or both ways
      auto add = [&](const std::vector<int>& masters, const std::vector<int>& slaves,
                     const std::vector<std::int32_t>& slave_nodes) {
        SurfaceContact c;
        c.name = part_names(masters);
        c.segments = exterior_segments(m, masters, &c.segment_elements, &c.segment_offset);
        c.slaves = slave_nodes.empty() ? exterior_nodes(m, slaves) : slave_nodes;
        untie(c);
        if (c.slaves.empty() || c.segments.empty())
          fail(cs.loc, "the contact has no slave nodes or no segments");
        // shell slaves: their faces lie half their thickness from their nodes
        double half = 0.0;
        for (const int p : slaves)
          half = std::max(half, 0.5 * m.registry.parts[static_cast<std::size_t>(p)].thickness);
        penalty_settings(c, half);
        c.stiffness = cs.stiffness == "element" ? SurfaceContact::Stiffness::Element
                      : cs.stiffness == "max"   ? SurfaceContact::Stiffness::Max
                                                : SurfaceContact::Stiffness::Mass;
        c.element_scale = cs.element_scale;
        m.surface_contacts.push_back(std::move(c));
      };
      const std::vector<std::int32_t> none;
      const std::vector<std::int32_t>& set_nodes =
          cs.slave_node_set >= 0
              ? m.registry.node_sets[static_cast<std::size_t>(cs.slave_node_set)].nodes
              : none;
      add(cs.master_parts, cs.slave_parts, set_nodes);
      if (cs.two_way && !cs.slave_parts.empty()) add(cs.slave_parts, cs.master_parts, none);
      continue;
    }
    RigidContact c;
    c.body = cs.master;
    c.name = spec.rigid[static_cast<std::size_t>(cs.master)].name;
    c.nodes = cs.slave_node_set >= 0
                  ? m.registry.node_sets[static_cast<std::size_t>(cs.slave_node_set)].nodes
                  : exterior_nodes(m, cs.slave_parts);
    if (c.nodes.empty()) fail(cs.loc, "the contact has no slave nodes");
    penalty_settings(c, 0.0);
    c.ft.assign(3 * c.nodes.size(), 0.0);
    m.contacts.push_back(std::move(c));
  }

  out.options.t_end = spec.end_time;
  out.options.dt_safety = spec.dt_safety;
  out.options.dt_fixed = spec.dt_fixed;
  out.options.max_cycles = spec.max_cycles;
  out.history_interval =
      spec.history_interval > 0.0 ? spec.history_interval : spec.end_time / 1000.0;
  out.field_interval = spec.field_interval;
  for (const std::string& name : spec.field_parts) {
    const int p = m.registry.find_part(name);
    if (p < 0) fail(spec.field_parts_loc, "field_parts: unknown part '" + name + "'");
    out.field_parts.push_back(p);
  }
  for (const HistorySpec& h : spec.histories) {
    HistoryProbe p;
    p.kind = h.kind;
    p.set = h.set;
    p.components = h.components;
    p.label = h.kind == ProbeKind::Stress
                  ? m.registry.element_sets[static_cast<std::size_t>(h.set)].name
                  : m.registry.node_sets[static_cast<std::size_t>(h.set)].name;
    out.probes.push_back(p);
  }
  if (m.particles.size() > 0) {  // the particles' energies and extremes
    HistoryProbe p;
    p.kind = ProbeKind::Sph;
    p.label = "sph";
    out.probes.push_back(p);
  }
  for (std::size_t r = 0; r < m.rigid_bodies.size(); ++r) {  // every rigid body's history
    HistoryProbe p;
    p.kind = ProbeKind::Rigid;
    p.set = static_cast<int>(r);
    p.label = m.rigid_bodies[r].name;
    out.probes.push_back(p);
  }
  return out;
}
}  // namespace

BuiltScene build_scene(const SceneSpec& spec) {
  BuiltScene out = build_scene_moved(spec, {});
  // initial penetrations to remove: the slave nodes moved onto the surfaces, then built again
  // (the elements' initial geometry, masses and material states come from the moved nodes)
  NodeMoves moves;
  std::size_t rc = 0, sc = 0;
  for (const ContactSpec& cs : spec.contacts) {
    const bool surface = !cs.master_parts.empty();
    const std::size_t n_models = surface && cs.two_way && !cs.slave_parts.empty() ? 2 : 1;
    if (!cs.slave_particles.empty()) {  // particles: moved below, on the final model
      (surface ? sc : rc) += 1;
      continue;
    }
    for (std::size_t k = 0; k < n_models; ++k) {
      // only the slaves move (not, for two-way contact, the masters' nodes as well)
      const bool mv = cs.remove_penetration && k == 0;
      const PenetrationReport r = surface ? surface_contact_penetrations(out.model, sc++, mv)
                                          : contact_penetrations(out.model, rc++, mv);
      for (const auto& [node, d] : r.moves) {
        auto& m = moves[node];  // a node in several contacts: the largest move per direction
        for (std::size_t i = 0; i < 3; ++i)
          if (std::abs(d[i]) > std::abs(m[i])) m[i] = d[i];
      }
    }
  }
  if (!moves.empty()) out = build_scene_moved(spec, moves);
  // penetrating particles are moved out onto the surface + their radius (the particles are
  // placed after the elements, so this does not change the mesh); a particle in several
  // contacts takes the largest move per direction
  std::map<std::int32_t, std::array<double, 3>> pmoves;
  rc = sc = 0;
  for (const ContactSpec& cs : spec.contacts) {
    const bool surface = !cs.master_parts.empty();
    const std::size_t n_models = surface && cs.two_way && !cs.slave_parts.empty() ? 2 : 1;
    if (cs.slave_particles.empty() || !cs.remove_penetration) {
      (surface ? sc : rc) += n_models;
      continue;
    }
    const PenetrationReport r = surface ? surface_contact_penetrations(out.model, sc++, true)
                                        : contact_penetrations(out.model, rc++, true);
    for (const auto& [p, d] : r.moves) {
      auto& mv = pmoves[p];
      for (std::size_t i = 0; i < 3; ++i)
        if (std::abs(d[i]) > std::abs(mv[i])) mv[i] = d[i];
    }
  }
  ParticleStore& ps = out.model.particles;
  for (const auto& [p, d] : pmoves) {
    const auto i = static_cast<std::size_t>(p);
    ps.x[i] += d[0];
    ps.y[i] += d[1];
    ps.z[i] += d[2];
  }
  if (!pmoves.empty())  // the searches of the particle contacts start again from the new places
    for (SurfaceContact& c : out.model.surface_contacts)
      if (c.particle_slaves) c.searches = 0;
  return out;
}

}  // namespace blunt
