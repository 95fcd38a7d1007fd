#include "engine/contact.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <variant>

#include "engine/simd.hpp"
#include "kernels/hex8.hpp"
#include "kernels/quad_projection.hpp"

namespace blunt {

bool g_contact_scalar_plane_test = false;

namespace {
// body(begin, end) over [0, n) in chunks of `chunk`: through the executor's pass when there is
// one, else serially. Each chunk writes only its own outputs (design.md Sec. 6).
template <class F>
void run_chunks(Executor* exec, int pass, std::size_t n, std::size_t chunk, F&& body) {
  const std::size_t nc = (n + chunk - 1) / chunk;
  if (exec == nullptr || pass < 0 || nc <= 1) {
    for (std::size_t b = 0; b < n; b += chunk) body(b, std::min(b + chunk, n));
    return;
  }
  // why one pointer: a std::function holding more than two pointers allocates, and this runs
  // every cycle (the search check)
  struct Ctx {
    F* body;
    std::size_t n, chunk;
  } ctx{&body, n, chunk};
  exec->run(pass, nc, [p = &ctx](std::size_t i) {
    (*p->body)(i * p->chunk, std::min((i + 1) * p->chunk, p->n));
  });
}
}  // namespace

std::vector<ContactChunk> make_contact_chunks(const Model& m) {
  std::vector<ContactChunk> out;
  for (std::size_t c = 0; c < m.contacts.size(); ++c) {
    const auto n = static_cast<std::uint32_t>(m.contacts[c].nodes.size());
    for (std::uint32_t b = 0; b < n; b += kContactChunk)
      out.push_back({static_cast<int>(c), b, std::min(b + kContactChunk, n)});
  }
  return out;
}


std::vector<std::array<std::int32_t, 4>> exterior_segments(const Model& m,
                                                           const std::vector<int>& parts,
                                                           std::vector<ElementRef>* elements,
                                                           std::vector<double>* offsets) {
  auto sorted_key = [](std::array<std::int32_t, 4> k) {
    std::sort(k.begin(), k.end());
    return k;
  };
  auto face = [](const HexGroup& g, std::size_t e, int f) {
    std::array<std::int32_t, 4> k;
    for (int j = 0; j < 4; ++j)
      k[static_cast<std::size_t>(j)] = g.conn[static_cast<std::size_t>(kHexFaces[f][j])][e];
    return k;
  };
  std::map<std::array<std::int32_t, 4>, int> count;
  for (const HexGroup& g : m.groups)
    for (std::size_t e = 0; e < g.num_elem; ++e)
      for (int f = 0; f < 6; ++f) ++count[sorted_key(face(g, e, f))];
  std::vector<std::array<std::int32_t, 4>> out;
  for (int p : parts)
    for (int gi : m.registry.parts[static_cast<std::size_t>(p)].groups) {
      const HexGroup& g = m.groups[static_cast<std::size_t>(gi)];
      for (std::size_t e = 0; e < g.num_elem; ++e)
        for (int f = 0; f < 6; ++f)
          if (count[sorted_key(face(g, e, f))] == 1) {
            out.push_back(face(g, e, f));
            if (elements) elements->push_back({gi, static_cast<std::int32_t>(e)});
            if (offsets) offsets->push_back(0.0);
          }
    }
  // shells: both faces, at half the thickness from the mid-surface (ElementRef::group < 0 marks
  // shell group -group - 1)
  for (int p : parts)
    for (int gi : m.registry.parts[static_cast<std::size_t>(p)].shell_groups) {
      const ShellGroup& g = m.shells[static_cast<std::size_t>(gi)];
      for (std::size_t e = 0; e < g.num_elem; ++e) {
        const std::array<std::int32_t, 4> q{g.conn[0][e], g.conn[1][e], g.conn[2][e], g.conn[3][e]};
        for (const auto& side : {q, std::array<std::int32_t, 4>{q[0], q[3], q[2], q[1]}}) {
          out.push_back(side);
          if (elements) elements->push_back({-gi - 1, static_cast<std::int32_t>(e)});
          if (offsets) offsets->push_back(0.5 * g.control.thickness);
        }
      }
    }
  return out;
}

std::vector<std::int32_t> exterior_nodes(const Model& m, const std::vector<int>& parts) {
  std::vector<std::int32_t> out;
  for (const auto& q : exterior_segments(m, parts)) out.insert(out.end(), q.begin(), q.end());
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

namespace {
Vec3<double> node_x(const NodeStore& n, std::int32_t j) {
  const auto i = static_cast<std::size_t>(j);
  return {n.x[i], n.y[i], n.z[i]};
}
}  // namespace

namespace {
Vec3<double> particle_x(const ParticleStore& ps, std::int32_t j) {
  const auto i = static_cast<std::size_t>(j);
  return {ps.x[i], ps.y[i], ps.z[i]};
}
// Slave k of a contact: position, velocity (v_{n-1/2}) and mass, from the nodes or particles.
Vec3<double> slave_x(const Model& m, const SurfaceContact& c, std::size_t k) {
  return c.particle_slaves ? particle_x(m.particles, c.slaves[k]) : node_x(m.nodes, c.slaves[k]);
}
Vec3<double> slave_v(const Model& m, bool particles, std::int32_t j) {
  const auto i = static_cast<std::size_t>(j);
  if (particles) return {m.particles.vx[i], m.particles.vy[i], m.particles.vz[i]};
  return {m.nodes.vx[i], m.nodes.vy[i], m.nodes.vz[i]};
}
double slave_mass(const Model& m, bool particles, std::int32_t j) {
  return particles ? m.particles.mass[static_cast<std::size_t>(j)]
                   : m.nodes.mass[static_cast<std::size_t>(j)];
}
// Adds f to the contact force of slave j.
void add_slave_force(Model& m, bool particles, std::int32_t j, const Vec3<double>& f) {
  const auto i = static_cast<std::size_t>(j);
  double* fx = particles ? m.pcx.data() : m.nodes.fcx.data();
  double* fy = particles ? m.pcy.data() : m.nodes.fcy.data();
  double* fz = particles ? m.pcz.data() : m.nodes.fcz.data();
  fx[i] += f.x;
  fy[i] += f.y;
  fz[i] += f.z;
}
}  // namespace

namespace {

// The part of a segment's element (hexahedron, or shell: group < 0).
int segment_part(const Model& m, const ElementRef& er) {
  return er.group >= 0 ? m.groups[static_cast<std::size_t>(er.group)].part
                       : m.shells[static_cast<std::size_t>(-er.group - 1)].part;
}

// The median mass of the nodes of the segments (of those whose element is in `part`, if >= 0).
double median_node_mass(const NodeStore& n, const std::vector<std::array<std::int32_t, 4>>& segs,
                        const std::vector<int>* seg_part, int part) {
  std::vector<std::int32_t> mn;
  for (std::size_t s = 0; s < segs.size(); ++s)
    if (part < 0 || (*seg_part)[s] == part) mn.insert(mn.end(), segs[s].begin(), segs[s].end());
  std::sort(mn.begin(), mn.end());
  mn.erase(std::unique(mn.begin(), mn.end()), mn.end());
  std::vector<double> mass(mn.size());
  for (std::size_t i = 0; i < mn.size(); ++i) mass[i] = n.mass[static_cast<std::size_t>(mn[i])];
  std::sort(mass.begin(), mass.end());
  return mass.empty() ? 0.0 : mass[mass.size() / 2];
}

void per_part_caps(const Model& m, SurfaceContact& c) {
  const std::size_t ns = c.segments.size();
  if (c.segment_elements.size() != ns) return;
  std::vector<int> seg_part(ns);
  std::vector<int> parts;
  for (std::size_t s = 0; s < ns; ++s) {
    seg_part[s] = segment_part(m, c.segment_elements[s]);
    parts.push_back(seg_part[s]);
  }
  std::sort(parts.begin(), parts.end());
  parts.erase(std::unique(parts.begin(), parts.end()), parts.end());
  if (parts.size() >= 2)  // several master parts: the median of each
    for (const int p : parts) {
      const double cap = median_node_mass(m.nodes, c.segments, &seg_part, p);
      for (std::size_t s = 0; s < ns; ++s)
        if (seg_part[s] == p) c.segment_cap[s] = cap;
    }
}

}  // namespace

void surface_contact_mass_caps(const Model& m, SurfaceContact& c) {
  const std::size_t ns = c.segments.size();
  c.segment_cap.assign(ns, median_node_mass(m.nodes, c.segments, nullptr, -1));
  per_part_caps(m, c);
  // and at most twice the segment's lightest node: its share of the spring, w_a^2 k with
  // k = penalty m_eff / dt^2 and m_eff <= cap / 2, then stays within the node's own bound
  // (an edge node of a small stiff part, the sternum's, under a heavier median was driven
  // unstable)
  for (std::size_t s = 0; s < ns; ++s) {
    double lightest = std::numeric_limits<double>::infinity();
    for (const std::int32_t a : c.segments[s])
      lightest = std::min(lightest, m.nodes.mass[static_cast<std::size_t>(a)]);
    if (lightest > 0.0) c.segment_cap[s] = std::min(c.segment_cap[s], 2.0 * lightest);
  }
}


void surface_contact_search(Model& m, SurfaceContact& c, Executor* exec, int pass) {
  if (c.segment_cap.size() != c.segments.size()) surface_contact_mass_caps(m, c);
  const NodeStore& n = m.nodes;
  const std::size_t ns = c.segments.size();
  if (c.margin <= 0.0) {  // half the mean segment edge, fixed at the first search
    double sum = 0.0;
    for (const auto& q : c.segments)
      for (int a = 0; a < 4; ++a) {
        const Vec3<double> d = node_x(n, q[static_cast<std::size_t>((a + 1) % 4)]) -
                               node_x(n, q[static_cast<std::size_t>(a)]);
        sum += std::sqrt(dot(d, d));
      }
    c.margin = ns > 0 ? 0.5 * sum / (4.0 * static_cast<double>(ns)) : 1e-3;
    // the median mass of the master nodes (not the least: the corner nodes of a block carry an
    // eighth of an element, and the penalty of every slave would drop by that much)
    c.master_mass = median_node_mass(n, c.segments, nullptr, -1);
    if (c.stiffness != SurfaceContact::Stiffness::Mass) {  // K A^2 / V of each segment's element
      c.k_element.assign(ns, 0.0);
      for (std::size_t s = 0; s < ns && !c.segment_elements.empty(); ++s) {
        const ElementRef& er = c.segment_elements[s];
        const auto& q = c.segments[s];
        const Vec3<double> a2 =
            cross(node_x(n, q[2]) - node_x(n, q[0]), node_x(n, q[3]) - node_x(n, q[1]));
        const double area = 0.5 * std::sqrt(dot(a2, a2));
        auto bulk_of = [](const MaterialParams& mat) {
          return std::visit([](const auto& mp) { return mp.bulk_modulus(); }, mat);
        };
        if (er.group >= 0) {
          const HexGroup& g = m.groups[static_cast<std::size_t>(er.group)];
          c.k_element[s] = c.element_scale * bulk_of(g.material) * area * area /
                           g.vol0[static_cast<std::size_t>(er.index)];
        } else {  // a shell: volume A t
          const ShellGroup& g = m.shells[static_cast<std::size_t>(-er.group - 1)];
          c.k_element[s] = c.element_scale * bulk_of(g.material) * area / g.control.thickness;
        }
      }
    }
  }
  double max_offset = 0.0;  // shells' faces lie this far from the segments (their mid-surface)
  for (const double o : c.segment_offset) max_offset = std::max(max_offset, o);
  const double infl = c.thickness + c.margin + max_offset;
  c.boxes.resize(ns);
  std::vector<double>& extent = c.seg_extent;
  extent.resize(ns);
  c.chunk_bounds.resize((ns + kSearchChunk - 1) / kSearchChunk);
  run_chunks(exec, pass, ns, kSearchChunk, [&](std::size_t b, std::size_t e) {
    std::array<double, 6> cb{1e300, 1e300, 1e300, -1e300, -1e300, -1e300};
    for (std::size_t s = b; s < e; ++s) {
      std::array<double, 6> bx{1e300, 1e300, 1e300, -1e300, -1e300, -1e300};
      for (std::int32_t j : c.segments[s]) {
        const Vec3<double> x = node_x(n, j);
        const double v[3] = {x.x, x.y, x.z};
        for (std::size_t d = 0; d < 3; ++d) {
          bx[d] = std::min(bx[d], v[d] - infl);
          bx[d + 3] = std::max(bx[d + 3], v[d] + infl);
        }
      }
      extent[s] = std::max({bx[3] - bx[0], bx[4] - bx[1], bx[5] - bx[2]});
      c.boxes[s] = bx;
      for (std::size_t d = 0; d < 3; ++d) {
        cb[d] = std::min(cb[d], bx[d]);
        cb[d + 3] = std::max(cb[d + 3], bx[d + 3]);
      }
    }
    c.chunk_bounds[b / kSearchChunk] = cb;
  });
  // The grid: cells of the median box extent (a box then covers at most 2 x 2 x 2 cells, mostly;
  // cells of the largest extent, as before, put hundreds of segments in a cell next to a few
  // large ones), made larger where the bounding box would hold more than 4 cells per segment.
  // (its bounds from the chunks' bounds: min and max do not depend on the order)
  std::array<double, 3> lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const auto& cb : c.chunk_bounds)
    for (std::size_t d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], cb[d]);
      hi[d] = std::max(hi[d], cb[d + 3]);
    }
  double cell = 0.0;
  if (ns > 0) {
    c.scratch_d.assign(extent.begin(), extent.end());
    std::nth_element(c.scratch_d.begin(), c.scratch_d.begin() + static_cast<std::ptrdiff_t>(ns / 2),
                     c.scratch_d.end());
    cell = c.scratch_d[ns / 2];
    const double vol = (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]);
    cell = std::max(cell, std::cbrt(vol / (4.0 * static_cast<double>(ns))));
  }
  cell = std::max(cell, 1e-12);
  std::array<std::int64_t, 3> dims{1, 1, 1};
  for (std::size_t d = 0; d < 3 && ns > 0; ++d)
    dims[d] = static_cast<std::int64_t>(std::floor((hi[d] - lo[d]) / cell)) + 1;
  const double inv = 1.0 / cell;
  auto index = [&](double x, std::size_t d) {
    return std::clamp(static_cast<std::int64_t>(std::floor((x - lo[d]) * inv)), std::int64_t{0},
                      dims[d] - 1);
  };
  const auto ncell = static_cast<std::size_t>(dims[0] * dims[1] * dims[2]);
  // each box's range of cells (in parallel), then a counting sort of (cell, segment) by cell:
  // each cell's segments in ascending order
  c.box_cells.resize(ns);
  run_chunks(exec, pass, ns, kSearchChunk, [&](std::size_t b, std::size_t e) {
    for (std::size_t s = b; s < e; ++s) {
      const auto& bx = c.boxes[s];
      c.box_cells[s] = {static_cast<std::int32_t>(index(bx[0], 0)),
                        static_cast<std::int32_t>(index(bx[1], 1)),
                        static_cast<std::int32_t>(index(bx[2], 2)),
                        static_cast<std::int32_t>(index(bx[3], 0)),
                        static_cast<std::int32_t>(index(bx[4], 1)),
                        static_cast<std::int32_t>(index(bx[5], 2))};
    }
  });
  c.cell_start.assign(ncell + 1, 0);
  auto for_cells = [&](std::size_t s, auto&& f) {
    const auto& r = c.box_cells[s];
    for (std::int64_t iz = r[2]; iz <= r[5]; ++iz)
      for (std::int64_t iy = r[1]; iy <= r[4]; ++iy) {
        const std::int64_t row = (iz * dims[1] + iy) * dims[0];
        for (std::int64_t ix = r[0]; ix <= r[3]; ++ix) f(static_cast<std::size_t>(row + ix));
      }
  };
  for (std::size_t s = 0; s < ns; ++s) for_cells(s, [&](std::size_t q) { ++c.cell_start[q + 1]; });
  for (std::size_t q = 0; q < ncell; ++q) c.cell_start[q + 1] += c.cell_start[q];
  c.cell_seg.resize(static_cast<std::size_t>(c.cell_start[ncell]));
  c.scratch.assign(c.cell_start.begin(), c.cell_start.end() - 1);  // fill positions
  for (std::size_t s = 0; s < ns; ++s)
    for_cells(s, [&](std::size_t q) {
      c.cell_seg[static_cast<std::size_t>(c.scratch[q]++)] = static_cast<std::int32_t>(s);
    });
  // candidates per slave, chunks in parallel, each into its own buffer; then joined in order
  const std::size_t nsl = c.slaves.size();
  c.cand_ptr.resize(nsl + 1);
  c.cand_ptr[0] = 0;
  // (small chunks: the slaves near the masters, which have all the candidates, are few and
  // consecutive in the slave list, and chunks of 1024 left them to one or two tasks)
  constexpr std::size_t kCandChunk = 128;
  const std::size_t nchunk = (nsl + kCandChunk - 1) / kCandChunk;
  c.chunk_cand.resize(nchunk);
  run_chunks(exec, pass, nsl, kCandChunk, [&](std::size_t b, std::size_t e) {
    std::vector<std::int32_t>& out = c.chunk_cand[b / kCandChunk];
    out.clear();
    for (std::size_t k = b; k < e; ++k) {
      const Vec3<double> p = slave_x(m, c, k);
      const std::size_t before = out.size();
      const bool in_grid = p.x >= lo[0] && p.x <= hi[0] && p.y >= lo[1] && p.y <= hi[1] &&
                           p.z >= lo[2] && p.z <= hi[2];
      if (in_grid) {
        const std::size_t q = static_cast<std::size_t>(
            (index(p.z, 2) * dims[1] + index(p.y, 1)) * dims[0] + index(p.x, 0));
        for (std::int32_t j = c.cell_start[q]; j < c.cell_start[q + 1]; ++j) {
          const std::int32_t s = c.cell_seg[static_cast<std::size_t>(j)];
          const auto& bx = c.boxes[static_cast<std::size_t>(s)];
          const auto& sq = c.segments[static_cast<std::size_t>(s)];
          if (p.x < bx[0] || p.x > bx[3] || p.y < bx[1] || p.y > bx[4] || p.z < bx[2] ||
              p.z > bx[5])
            continue;
          if (!c.particle_slaves && std::find(sq.begin(), sq.end(), c.slaves[k]) != sq.end())
            continue;       // its own face
          out.push_back(s);  // ascending: a cell's segments are
        }
      }
      c.cand_ptr[k + 1] = static_cast<std::int32_t>(out.size() - before);
    }
  });
  for (std::size_t k = 0; k < nsl; ++k) c.cand_ptr[k + 1] += c.cand_ptr[k];
  c.cand.resize(static_cast<std::size_t>(c.cand_ptr[nsl]));
  for (std::size_t ch = 0; ch < nchunk; ++ch)
    std::copy(c.chunk_cand[ch].begin(), c.chunk_cand[ch].end(),
              c.cand.begin() + c.cand_ptr[ch * kCandChunk]);
  if (c.involved.empty()) {
    if (!c.particle_slaves) c.involved = c.slaves;
    for (const auto& q : c.segments) c.involved.insert(c.involved.end(), q.begin(), q.end());
    std::sort(c.involved.begin(), c.involved.end());
    c.involved.erase(std::unique(c.involved.begin(), c.involved.end()), c.involved.end());
  }
  c.ref.resize(3 * c.involved.size());
  run_chunks(exec, pass, c.involved.size(), kSearchChunk, [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      const Vec3<double> x = node_x(n, c.involved[k]);
      c.ref[3 * k] = x.x;
      c.ref[3 * k + 1] = x.y;
      c.ref[3 * k + 2] = x.z;
    }
  });
  if (c.particle_slaves) {
    c.slave_ref.resize(3 * c.slaves.size());
    for (std::size_t k = 0; k < c.slaves.size(); ++k) {
      const Vec3<double> x = slave_x(m, c, k);
      c.slave_ref[3 * k] = x.x;
      c.slave_ref[3 * k + 1] = x.y;
      c.slave_ref[3 * k + 2] = x.z;
    }
  }
  c.hit.resize(c.slaves.size(), -1);
  if (c.friction > 0.0) c.ft.resize(3 * c.slaves.size(), 0.0);
  // the narrow phase runs over the slaves with candidates only (they are few, and contiguous
  // in the slave list: chunks of all slaves left most of the work in a few of them); the others
  // are out of contact until the next search
  c.active.clear();
  for (std::size_t k = 0; k < c.slaves.size(); ++k) {
    if (c.cand_ptr[k + 1] > c.cand_ptr[k]) {
      c.active.push_back(static_cast<std::int32_t>(k));
    } else {
      c.hit[k] = -1;
      if (c.friction > 0.0) c.ft[3 * k] = c.ft[3 * k + 1] = c.ft[3 * k + 2] = 0.0;
    }
  }
  c.hit_w.resize(4 * c.slaves.size());
  c.hit_f.resize(3 * c.slaves.size());
  c.hit_pen.resize(c.slaves.size());
  c.hit_pen0.resize(c.slaves.size());
  c.hit_power.resize(c.slaves.size());
  c.cand_segs_stale = true;
  c.drift = 0.0;  // the reference positions are the current ones
  ++c.searches;
}

bool surface_contact_update_search(Model& m, SurfaceContact& c, Executor* exec, int pass) {
  if (c.segment_cap.size() != c.segments.size()) surface_contact_mass_caps(m, c);
  // (not in a checkpoint: each cycle's chunks write it before the scatter reads it)
  if (c.hit_power.size() != c.slaves.size()) c.hit_power.assign(c.slaves.size(), 0.0);
  if (c.searches == 0) {
    surface_contact_search(m, c, exec, pass);
    return true;
  }
  // has a node (or particle slave) moved more than half the margin since the last search? Not
  // when the solver's bound on the nodes' displacement says no (particles have no such bound);
  // else the exact check, chunks in parallel, each setting only its own flag
  if (!c.particle_slaves && c.drift < 0.5 * c.margin * (1.0 - 1e-9)) return false;
  const NodeStore& n = m.nodes;
  const double lim2 = 0.25 * c.margin * c.margin;
  const std::size_t ni = c.involved.size(), np = c.slave_ref.size() / 3;
  const std::size_t ci = (ni + kSearchChunk - 1) / kSearchChunk;
  c.moved.assign(ci + (np + kSearchChunk - 1) / kSearchChunk, 0);
  run_chunks(exec, pass, ci * kSearchChunk + np, kSearchChunk,
             [&](std::size_t b, std::size_t e) {
               std::uint8_t moved = 0;
               for (std::size_t j = b; j < e && !moved; ++j) {
                 double dx, dy, dz;
                 if (j < ci * kSearchChunk) {  // nodes (the last chunk padded)
                   if (j >= ni) break;
                   const auto i = static_cast<std::size_t>(c.involved[j]);
                   dx = n.x[i] - c.ref[3 * j];
                   dy = n.y[i] - c.ref[3 * j + 1];
                   dz = n.z[i] - c.ref[3 * j + 2];
                 } else {  // particle slaves
                   const std::size_t k = j - ci * kSearchChunk;
                   const Vec3<double> x = slave_x(m, c, k);
                   dx = x.x - c.slave_ref[3 * k];
                   dy = x.y - c.slave_ref[3 * k + 1];
                   dz = x.z - c.slave_ref[3 * k + 2];
                 }
                 moved = dx * dx + dy * dy + dz * dz > lim2;
               }
               c.moved[b / kSearchChunk] = moved;
             });
  if (std::find(c.moved.begin(), c.moved.end(), std::uint8_t{1}) == c.moved.end()) return false;
  surface_contact_search(m, c, exec, pass);
  return true;
}

namespace {
// Coulomb friction as an elastic-plastic tangential spring with a return map (the incremental
// form of e.g. Wriggers, Computational Contact Mechanics, 2nd ed., Sec. 5.2): the stored
// tangential force ft, turned into the current tangent plane (its magnitude kept), takes the
// tangential relative displacement of the last step, -k dt_prev v_t, and is capped at mu fn.
// A spring of the positions, not a viscous law of the velocity: while sticking it stores and
// returns energy like the normal penalty, so the energy balance holds (a regularised
// velocity-based friction tried first lost 10-70 % of it in stick phases).
Vec3<double> friction_force(double* ft, const Vec3<double>& nrm, const Vec3<double>& vrel, double k,
                            double dt_prev, double mu, double fn) {
  Vec3<double> t{ft[0], ft[1], ft[2]};
  const double m0 = std::sqrt(dot(t, t));
  t = t - dot(t, nrm) * nrm;
  const double m1 = std::sqrt(dot(t, t));
  if (m1 > 0.0) t = (m0 / m1) * t;
  t = t - (k * dt_prev) * (vrel - dot(vrel, nrm) * nrm);
  const double cap = mu * std::max(fn, 0.0), mt = std::sqrt(dot(t, t));
  if (mt > cap) t = (mt > 0.0 ? cap / mt : 0.0) * t;
  ft[0] = t.x;
  ft[1] = t.y;
  ft[2] = t.z;
  return t;
}
}  // namespace

namespace {
constexpr std::size_t kPlaneSize = 8;  // values per segment in SurfaceContact::seg_plane
}  // namespace

void surface_contact_planes_prepare(SurfaceContact& c) {
  if (!c.cand_segs_stale) return;
  // a new search: the candidate segments, ascending
  c.seg_mark.assign(c.segments.size(), 0);
  for (std::int32_t q : c.cand) c.seg_mark[static_cast<std::size_t>(q)] = 1;
  c.cand_segs.clear();
  for (std::size_t s = 0; s < c.segments.size(); ++s)
    if (c.seg_mark[s] != 0) c.cand_segs.push_back(static_cast<std::int32_t>(s));
  c.seg_plane.resize(kPlaneSize * c.segments.size());
  c.cand_segs_stale = false;
}

void surface_contact_planes_range(const Model& m, SurfaceContact& c, std::size_t b,
                                  std::size_t e) {
  const NodeStore& n = m.nodes;
  for (std::size_t i = b; i < e; ++i) {
    const auto seg = static_cast<std::size_t>(c.cand_segs[i]);
    double* pl = c.seg_plane.data() + kPlaneSize * seg;
    bool alive = true;
    if (!c.segment_elements.empty()) {
      const ElementRef& er = c.segment_elements[seg];
      if (er.group >= 0) {
        const HexGroup& g = m.groups[static_cast<std::size_t>(er.group)];
        alive = g.alive_state < 0 ||
                g.state(g.alive_state, static_cast<std::size_t>(er.index)) != 0.0;
      } else {
        alive = m.shells[static_cast<std::size_t>(-er.group - 1)].alive(
            static_cast<std::size_t>(er.index));
      }
    }
    const auto& q = c.segments[seg];
    const Vec3<double> x[4] = {node_x(n, q[0]), node_x(n, q[1]), node_x(n, q[2]), node_x(n, q[3])};
    const Vec3<double> nd = cross(x[2] - x[0], x[3] - x[1]);
    const double len = std::sqrt(dot(nd, nd));
    Vec3<double> u{0, 0, 0}, ctr{0, 0, 0};
    // a degenerate face (zero diagonals' normal) is never rejected: an infinite warp
    double warp = std::numeric_limits<double>::infinity();
    if (len > 0.0) {
      u = (1.0 / len) * nd;
      ctr = 0.25 * (x[0] + x[1] + x[2] + x[3]);
      warp = std::abs(dot(x[0] - ctr, u)) + std::abs(dot(x[1] - ctr, u));
    }
    pl[0] = ctr.x;
    pl[1] = ctr.y;
    pl[2] = ctr.z;
    pl[3] = u.x;
    pl[4] = u.y;
    pl[5] = u.z;
    pl[6] = alive ? warp : -1.0;  // negative: eroded
    pl[7] = c.segment_offset.empty() ? 0.0 : c.segment_offset[seg];
  }
}

void surface_contact_planes(const Model& m, SurfaceContact& c, Executor* exec, int pass) {
  surface_contact_planes_prepare(c);
  run_chunks(exec, pass, c.cand_segs.size(), kPlaneChunk, [&](std::size_t b, std::size_t e) {
    surface_contact_planes_range(m, c, b, e);
  });
}

namespace {
// The narrow phase projects the slaves' candidate segments kProjBatch at a time, one pair
// (slave, segment) per lane (kernels/quad_projection.hpp): a projection is a chain of dependent
// divisions, so lanes run the pairs side by side, and pairs of several slaves fill the lanes.
// Each lane gives the scalar projection's bits, and a lone pair takes the scalar path, so the
// results do not depend on how pairs are grouped.
constexpr std::size_t kProjBatch = simd::kLanes > 1 ? simd::kLanes : 1;

// Candidate pairs that passed the plane test, and their projections (field-major).
struct PairBlock {
  static constexpr std::size_t kCap = 16 * kProjBatch;
  enum Field { kXi, kEta, kW0, kPx = kW0 + 4, kNx = kPx + 3, kGap = kNx + 3, kDist, kFields };
  std::size_t count = 0;
  alignas(64) std::int32_t seg[kCap];
  alignas(64) double p[3][kCap];  // the slave's position
  alignas(64) double v[kFields][kCap];
  QuadProjection projection(std::size_t l) const {
    QuadProjection o;
    o.xi = v[kXi][l];
    o.eta = v[kEta][l];
    for (std::size_t a = 0; a < 4; ++a) o.w[a] = v[kW0 + a][l];
    o.point = {v[kPx][l], v[kPx + 1][l], v[kPx + 2][l]};
    o.normal = {v[kNx][l], v[kNx + 1][l], v[kNx + 2][l]};
    o.gap = v[kGap][l];
    o.distance = v[kDist][l];
    return o;
  }
};

template <class T>
void store_projection(const QuadProjectionLanes<T>& r, PairBlock& out, std::size_t l) {
  const T* f[PairBlock::kFields] = {&r.xi,       &r.eta,      &r.w[0],     &r.w[1],     &r.w[2],
                                    &r.w[3],     &r.point.x,  &r.point.y,  &r.point.z,  &r.normal.x,
                                    &r.normal.y, &r.normal.z, &r.gap,      &r.distance};
  for (std::size_t k = 0; k < PairBlock::kFields; ++k) simd::store(&out.v[k][l], *f[k]);
}

// Projects every pair of the block.
void project_pairs(const NodeStore& n, const SurfaceContact& c, PairBlock& pb) {
  std::size_t l0 = 0;
#if BLUNT_ENABLE_SIMD
  using simd::Batch;
  constexpr std::size_t L = simd::kLanes;
  for (; l0 + 1 < pb.count; l0 += L) {  // two pairs or more left
    const std::size_t live = std::min(L, pb.count - l0);
    alignas(64) std::int32_t idx[4][L];
    for (std::size_t l = 0; l < L; ++l) {  // idle lanes repeat the first pair
      const std::size_t e = l0 + (l < live ? l : 0);
      const auto& q = c.segments[static_cast<std::size_t>(pb.seg[e])];
      for (std::size_t a = 0; a < 4; ++a) idx[a][l] = q[a];
      if (l >= live)
        for (std::size_t d = 0; d < 3; ++d) pb.p[d][l0 + l] = pb.p[d][l0];
    }
    Vec3<Batch> x[4];
    for (std::size_t a = 0; a < 4; ++a)
      x[a] = {simd::gather_batch(n.x.data(), idx[a]), simd::gather_batch(n.y.data(), idx[a]),
              simd::gather_batch(n.z.data(), idx[a])};
    const Vec3<Batch> p{Batch::load_aligned(&pb.p[0][l0]), Batch::load_aligned(&pb.p[1][l0]),
                        Batch::load_aligned(&pb.p[2][l0])};
    store_projection(project_on_quad_lanes<Batch>(x, p), pb, l0);
  }
#endif
  for (; l0 < pb.count; ++l0) {
    const auto& q = c.segments[static_cast<std::size_t>(pb.seg[l0])];
    const Vec3<double> x[4] = {node_x(n, q[0]), node_x(n, q[1]), node_x(n, q[2]), node_x(n, q[3])};
    const Vec3<double> p{pb.p[0][l0], pb.p[1][l0], pb.p[2][l0]};
    store_projection(project_on_quad_lanes<double>(x, p), pb, l0);
  }
}

// how far behind a face a slave may be and still count: nodes, the thickness and two margins
// (a node pushed through in one step); particles, their radius (part of the thickness) behind
// the face at most: a particle as large as a thin part (coarse SPH against 13 mm cartilage)
// would otherwise take the part's far face, which lies within two margins, and be pulled
// through it
double contact_reach(const SurfaceContact& c) {
  return c.particle_slaves ? c.thickness : c.thickness + 2.0 * c.margin;
}

// The cheap rejection, on the segments' planes (surface_contact_planes): the candidates
// cand[from, to) of a slave at p that lie within reach of their segment's plane join the block
// (which has room for them).
void plane_test(const SurfaceContact& c, std::int32_t from, std::int32_t to, const Vec3<double>& p,
                PairBlock& pb) {
  const double reach = contact_reach(c);
  std::int32_t j = from;
#if BLUNT_ENABLE_SIMD && defined(__AVX512F__) && defined(__AVX512VL__)
  // 8 candidates at a time: their plane records (8 doubles, aligned) loaded and transposed, the
  // same tests in the same operations as the scalar loop below (NaN included: every comparison
  // is the negation of the scalar loop's `continue` test), the survivors compressed in order
  // (why: the scalar loop's unpredictable branches made it the largest contact function of
  // case A, bench/README.md "Contact")
  if (!g_contact_scalar_plane_test) {
    const double* planes = c.seg_plane.data();
    const __m512d vpx = _mm512_set1_pd(p.x), vpy = _mm512_set1_pd(p.y), vpz = _mm512_set1_pd(p.z);
    const __m512d vreach = _mm512_set1_pd(reach), vthick = _mm512_set1_pd(c.thickness);
    const __m512d zero = _mm512_setzero_pd();
    // the last group of fewer than 8 runs in the lanes as well, its idle lanes on the first
    // candidate's record and masked out (why: most slaves have fewer than 8 candidates)
    for (; j < to; j += 8) {
      const std::int32_t* sg = c.cand.data() + j;
      const int live = std::min(8, to - j);
      const auto live_mask = static_cast<__mmask8>((1u << live) - 1u);
      const auto rec = [&](int l) {
        return _mm512_load_pd(planes + kPlaneSize * static_cast<std::size_t>(sg[l < live ? l : 0]));
      };
      __m512d f[8];  // ctr x y z, normal x y z, warp, off
      simd::transpose8x8(rec(0), rec(1), rec(2), rec(3), rec(4), rec(5), rec(6), rec(7), f);
      const __m512d dx = _mm512_sub_pd(vpx, f[0]), dy = _mm512_sub_pd(vpy, f[1]),
                    dz = _mm512_sub_pd(vpz, f[2]);
      // dot(p - ctr, u) as kernels/tensor.hpp's dot: fma(z, z, fma(y, y, x * x))
      const __m512d dt =
          _mm512_fmadd_pd(dz, f[5], _mm512_fmadd_pd(dy, f[4], _mm512_mul_pd(dx, f[3])));
      const __m512d warp = f[6], off = f[7];
      const __m512d d = _mm512_sub_pd(dt, off);
      // std::min(reach, off) is (off < reach ? off : reach), as _mm512_min_pd(off, reach)
      const __m512d reach_seg = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(off, zero, _CMP_GT_OQ),
                                                     vreach, _mm512_min_pd(off, vreach));
      const __mmask8 keep =
          live_mask & _mm512_cmp_pd_mask(warp, zero, _CMP_NLT_UQ) &
          _mm512_cmp_pd_mask(_mm512_sub_pd(d, warp), vthick, _CMP_NGE_UQ) &
          _mm512_cmp_pd_mask(_mm512_add_pd(d, warp), _mm512_sub_pd(zero, reach_seg),
                             _CMP_NLE_UQ);
      const auto n_keep = static_cast<unsigned>(__builtin_popcount(keep));
      const auto out = static_cast<__mmask8>((1u << n_keep) - 1u);
      const __m256i vseg = _mm256_maskz_loadu_epi32(live_mask, sg);
      _mm256_mask_storeu_epi32(pb.seg + pb.count, out, _mm256_maskz_compress_epi32(keep, vseg));
      _mm512_mask_storeu_pd(pb.p[0] + pb.count, out, vpx);
      _mm512_mask_storeu_pd(pb.p[1] + pb.count, out, vpy);
      _mm512_mask_storeu_pd(pb.p[2] + pb.count, out, vpz);
      pb.count += n_keep;
    }
  }
#endif
  for (; j < to; ++j) {
    const std::int32_t seg = c.cand[static_cast<std::size_t>(j)];
    // the distance to the plane through the centroid with the normal of the diagonals, widened
    // by the face's warp (its nodes' spread about that plane)
    const double* pl = c.seg_plane.data() + kPlaneSize * static_cast<std::size_t>(seg);
    const double warp = pl[6];
    if (warp < 0.0) continue;  // an eroded element has left the surface
    // a shell's face lies `off` from its mid-surface (the segment); a slave counts against the
    // face of the side it is on only (not through the mid-surface)
    const double off = pl[7];
    const double reach_seg = off > 0.0 ? std::min(reach, off) : reach;
    const Vec3<double> ctr{pl[0], pl[1], pl[2]}, u{pl[3], pl[4], pl[5]};
    const double d = dot(p - ctr, u) - off;
    if (d - warp >= c.thickness || d + warp <= -reach_seg) continue;
    pb.seg[pb.count] = seg;
    pb.p[0][pb.count] = p.x;
    pb.p[1][pb.count] = p.y;
    pb.p[2][pb.count] = p.z;
    ++pb.count;
  }
}

// The running choice of a slave's segment over its projected candidates.
struct SegmentChoice {
  std::int32_t seg = -1;
  bool explained = false;
  bool shallow = false;
  QuadProjection best;
};

// The slave's last step, for telling the face it came through from faces it merely lies behind
// (nodes == nullptr: no history, as for the initial-penetration report).
struct Approach {
  const NodeStore* nodes = nullptr;
  Vec3<double> v_slave{0, 0, 0};  // m/s, v_{n-1/2}
  double dt_prev = 0.0;           // s
  double pen_prev = 0.0;          // m, its penetration in the last cycle (0: not in contact)
};

// Whether the slave's penetration pen of segment seg (projection pr) is what its approach in the
// last step can explain: the growth beyond the approach (the entry depth of surface_contact_chunk)
// under a tenth of the margin. A jump beyond that is a face the slave did not come through.
bool approach_explains(const SurfaceContact& c, const Approach& ap, std::size_t seg,
                       const QuadProjection& pr, double pen) {
  if (ap.nodes == nullptr) return true;
  // within the slack whatever the approach (the usual case: no velocities to interpolate)
  if (pen - ap.pen_prev <= 0.1 * c.margin) return true;
  const NodeStore& n = *ap.nodes;
  const auto& q = c.segments[seg];
  Vec3<double> vm{0, 0, 0};
  for (int a = 0; a < 4; ++a) {
    const auto i = static_cast<std::size_t>(q[static_cast<std::size_t>(a)]);
    vm = vm + pr.w[a] * Vec3<double>{n.vx[i], n.vy[i], n.vz[i]};
  }
  const double grow = std::max(-dot(ap.v_slave - vm, pr.normal), 0.0) * ap.dt_prev;
  return pen - ap.pen_prev <= grow + 0.1 * c.margin;
}

// Takes the projected pairs [from, to) of the block (one slave's, in its candidates' order) into
// the choice; prev is the slave's segment of the last cycle (-1: none).
void choose_segment(const SurfaceContact& c, std::int32_t prev, const Approach& ap,
                    const PairBlock& pb, std::size_t from, std::size_t to, SegmentChoice& ch) {
  const double reach = contact_reach(c);
  for (std::size_t h = from; h < to; ++h) {
    const auto seg = static_cast<std::size_t>(pb.seg[h]);
    const double gap = pb.v[PairBlock::kGap][h], dist = pb.v[PairBlock::kDist][h];
    const double off = c.seg_plane[kPlaneSize * seg + 7];
    const double reach_seg = off > 0.0 ? std::min(reach, off) : reach;
    // A segment counts where the node projects into it (the closest point is the foot of the
    // normal) with the gap within the thickness but not beyond the reach. Just outside the
    // segment (a lateral offset up to a quarter of the margin, an eighth of the mean edge) it
    // still counts once the node is through the face's plane (g < 0): nodes on the outer edge
    // of a master surface, as in matching meshes, then keep their contact while the parts bulge
    // instead of flickering on and off (which fed energy in); within the thickness only inside,
    // or the side faces next to an edge would push nodes sideways.
    const double lateral2 = dist * dist - gap * gap;
    const bool inside = dist <= std::abs(gap) * (1.0 + 1e-9) + 1e-12 * c.margin;
    const bool near = lateral2 <= 0.0625 * c.margin * c.margin;
    const double g = gap - off;  // the gap to the face
    if (!((inside && g < c.thickness) || (near && g < 0.0)) || !(g > -reach_seg)) continue;
    // Just outside, only the segment it was on in the last cycle: a node that slides over the
    // edge keeps its contact, but one that arrives under a convex corner (below the bottom
    // face of an impactor, next to the side face whose plane it is behind) is not pushed
    // sideways by the side face. (Locally the two are mirror images; only the history tells.)
    if (!inside && static_cast<std::int32_t>(seg) != prev) continue;
    // Which face a node inside the master went through. First the faces whose penetration
    // the slave's approach in the last step explains (approach_explains): a node of a fine
    // slave mesh that has just come through the top face of a coarse master brick, a few
    // millimetres from its side face, lies that far behind the side face's plane too, and the
    // side face would take it with all that depth as entry depth, which the spring does not
    // resist, and let it through (tests/contact_test.cpp, FineMasterOnACoarseSlaveNeedsBothWays).
    // Then, among the shallow candidates (less than an eighth of the mean edge behind the face),
    // the deepest: a node pushed through a face near an edge also lies on the side faces of that
    // edge, with no penetration of them. Deeper candidates only when there is no shallow one, and
    // then the shallowest: for a thin master (an impactor's plate) the side faces across the body
    // lie that deep behind the node that has just come through the bottom face.
    const QuadProjection pr = pb.projection(h);
    const bool explained = approach_explains(c, ap, seg, pr, c.thickness - g);
    const bool shallow = g > c.thickness - 0.25 * c.margin;
    const bool better =
        ch.seg < 0 || (explained && !ch.explained) ||
        (explained == ch.explained &&
         ((shallow && !ch.shallow) ||
          (shallow == ch.shallow && (shallow ? g < ch.best.gap : g > ch.best.gap))));
    if (better) {
      ch.best = pr;
      ch.best.gap = g;
      ch.seg = static_cast<std::int32_t>(seg);
      ch.explained = explained;
      ch.shallow = shallow;
    }
  }
}

// The segment slave k of contact c touches at the current positions (-1: none) and the closest
// point on it; prev is the segment of the last cycle (-1: none). Any number of candidates: they
// are taken a block at a time.
std::int32_t select_segment(const Model& m, const SurfaceContact& c, std::size_t k,
                            std::int32_t prev, QuadProjection& best, const Approach& ap = {}) {
  const Vec3<double> p = slave_x(m, c, k);
  SegmentChoice ch;
  PairBlock pb;
  for (std::int32_t j = c.cand_ptr[k]; j < c.cand_ptr[k + 1];) {
    const std::int32_t to = std::min(c.cand_ptr[k + 1], j + static_cast<std::int32_t>(PairBlock::kCap));
    pb.count = 0;
    plane_test(c, j, to, p, pb);
    project_pairs(m.nodes, c, pb);
    choose_segment(c, prev, ap, pb, 0, pb.count, ch);
    j = to;
  }
  best = ch.best;
  return ch.seg;
}

// The segments of the slaves c.active[begin, end) (at most kSurfaceChunk) into seg and best:
// their candidates that pass the plane test are projected together, a block at a time.
void select_segments(const Model& m, const SurfaceContact& c, std::uint32_t begin,
                     std::uint32_t end, double dt_prev, std::int32_t* seg, QuadProjection* best) {
  PairBlock pb;
  std::size_t start[kSurfaceChunk + 1];
  std::uint32_t pending = begin;  // the first slave whose pairs are in the block
  auto approach = [&](std::size_t k) {
    return Approach{&m.nodes, slave_v(m, c.particle_slaves, c.slaves[k]), dt_prev,
                    c.hit[k] >= 0 ? c.hit_pen[k] : 0.0};
  };
  auto flush = [&](std::uint32_t upto) {
    project_pairs(m.nodes, c, pb);
    for (std::uint32_t j = pending; j < upto; ++j) {
      SegmentChoice ch;
      const auto k = static_cast<std::size_t>(c.active[j]);
      choose_segment(c, c.hit[k], approach(k), pb, start[j - begin], start[j - begin + 1], ch);
      seg[j - begin] = ch.seg;
      best[j - begin] = ch.best;
    }
    pb.count = 0;
    pending = upto;
  };
  for (std::uint32_t j = begin; j < end; ++j) {
    const auto k = static_cast<std::size_t>(c.active[j]);
    const std::int32_t from = c.cand_ptr[k], to = c.cand_ptr[k + 1];
    const auto ncand = static_cast<std::size_t>(to - from);
    if (pb.count + ncand > PairBlock::kCap) flush(j);
    if (ncand > PairBlock::kCap) {  // a slave with more candidates than a block: on its own
      seg[j - begin] = select_segment(m, c, k, c.hit[k], best[j - begin], approach(k));
      pending = j + 1;
      continue;
    }
    start[j - begin] = pb.count;
    plane_test(c, from, to, slave_x(m, c, k), pb);
    start[j - begin + 1] = pb.count;
  }
  flush(end);
}
}  // namespace

void surface_contact_chunk(Model& m, SurfaceContact& c, std::uint32_t begin, std::uint32_t end,
                           double dt_k, double dt_prev) {
  const NodeStore& n = m.nodes;
  const double inv_dt2 = 1.0 / (dt_k * dt_k);
  std::int32_t sel[kSurfaceChunk];
  QuadProjection sel_best[kSurfaceChunk];
  for (std::uint32_t j = begin; j < end; ++j) {
    if ((j - begin) % kSurfaceChunk == 0)  // the segments of the next kSurfaceChunk slaves
      select_segments(m, c, j, std::min(j + kSurfaceChunk, end), dt_prev, sel, sel_best);
    const auto k = static_cast<std::size_t>(c.active[j]);
    const std::int32_t prev = c.hit[k];
    c.hit[k] = -1;
    double ft[3] = {0.0, 0.0, 0.0};  // the stored friction force: kept only while in contact
    if (c.friction > 0.0)
      for (std::size_t d = 0; d < 3; ++d) std::swap(ft[d], c.ft[3 * k + d]);
    const std::int32_t s = c.slaves[k];
    const std::int32_t best_seg = sel[(j - begin) % kSurfaceChunk];
    const QuadProjection& best = sel_best[(j - begin) % kSurfaceChunk];
    if (best_seg < 0) continue;
    const auto& q = c.segments[static_cast<std::size_t>(best_seg)];
    Vec3<double> vm{0, 0, 0};
    for (int a = 0; a < 4; ++a) {
      const auto i = static_cast<std::size_t>(q[static_cast<std::size_t>(a)]);
      vm = vm + best.w[a] * Vec3<double>{n.vx[i], n.vy[i], n.vz[i]};
    }
    // why the slave's mass (as if the master node matched it), capped by the master nodes'
    // median mass: a stiffness that varied with the contact point (an interpolated master mass)
    // would not derive from a potential, and the sliding contact of soft blocks then gained energy;
    // the cap keeps a heavy slave (a rigid part's node) from driving light master nodes
    // unstable (k dt^2 / m beyond the penalty bound)
    const double ms =
        std::min(slave_mass(m, c.particle_slaves, s), c.segment_cap[static_cast<std::size_t>(best_seg)]);
    const double meff = 0.5 * ms;
    double stiff = c.penalty * meff * inv_dt2;
    if (c.stiffness != SurfaceContact::Stiffness::Mass) {
      const double ke =
          std::min(c.k_element[static_cast<std::size_t>(best_seg)], 2.0 * meff * inv_dt2);
      stiff = c.stiffness == SurfaceContact::Stiffness::Element ? ke : std::max(ke, stiff);
    }
    const Vec3<double> vrel = slave_v(m, c.particle_slaves, s) - vm;
    const double vn = dot(vrel, best.normal);
    // The entry depth: in one step a slave's penetration cannot grow by more than its approach,
    // |v_n| dt_prev. (No slack beyond it: with 1.5 |v_n| dt_prev plus a hundredth of the margin,
    // every slow entry of a particle was resisted from a depth its motion had not paid for, and the
    // mediastinum's particles, rattling against the walls of the cavity, drew 52 J from that in the
    // 10 ms of Bir case B (E_contact -66 J against the impactor's 112 J); without it, +0.2 J. The
    // cost is a spring that may start from a slightly smaller depth when the master moves faster
    // than its interpolated velocity says: dissipative.) A larger jump was not caused by its
    // motion: a thick contact (a particle's radius) reaching over the edge of a small segment, a
    // move to another part's face lying deeper, a face uncovered by erosion. The excess becomes the
    // slave's entry depth, which the spring does not resist: it acts on the penetration beyond it
    // (its force starts from zero, as with LS-DYNA's IGNORE option), and the depth shrinks as the
    // slave backs out. A spring loaded at once with the whole jump would release it as a blast (a
    // 1.3 mm entry of a particle on a rib edge gave its light nodes 250 m/s in one step; a 3.8 mm
    // jump to the sternum, 99 J).
    const double pen = c.thickness - best.gap;
    const double grow = std::max(-vn, 0.0) * dt_prev;
    double pen0 = prev >= 0 ? c.hit_pen0[k] + std::max(0.0, pen - c.hit_pen[k] - grow)
                            : std::max(0.0, pen - grow);
    pen0 = std::min(pen0, pen);
    const double depth = pen - pen0;
    const double damp = c.damping > 0.0 && (depth > 0.0 || pen0 <= 0.0)
                            ? c.damping * 2.0 * std::sqrt(stiff * meff)
                            : 0.0;
    const double fn = stiff * depth - damp * std::min(vn, 0.0);
    c.hit[k] = best_seg;
    c.hit_pen[k] = pen;
    c.hit_pen0[k] = pen0;
    for (int a = 0; a < 4; ++a) c.hit_w[4 * k + static_cast<std::size_t>(a)] = best.w[a];
    Vec3<double> f = fn * best.normal;
    if (c.friction > 0.0) {
      f = f + friction_force(ft, best.normal, vrel, stiff, dt_prev, c.friction, fn);
      for (std::size_t d = 0; d < 3; ++d) c.ft[3 * k + d] = ft[d];
    }
    c.hit_f[3 * k] = f.x;
    c.hit_f[3 * k + 1] = f.y;
    c.hit_f[3 * k + 2] = f.z;
    // the power of the pair: f on the slave, -N_a f on the segment's nodes
    c.hit_power[k] = dot(f, vrel);
  }
}

std::int32_t surface_contact_scatter(Model& m, const SurfaceContact& c, double& max_pen,
                                     double& power) {
  NodeStore& n = m.nodes;
  std::int32_t active = 0;
  for (const std::int32_t ka : c.active) {  // ascending; the others have no hit
    const auto k = static_cast<std::size_t>(ka);
    if (c.hit[k] < 0) continue;
    ++active;
    max_pen = std::max(max_pen, c.hit_pen[k]);
    power += c.hit_power[k];
    const double f[3] = {c.hit_f[3 * k], c.hit_f[3 * k + 1], c.hit_f[3 * k + 2]};
    add_slave_force(m, c.particle_slaves, c.slaves[k], {f[0], f[1], f[2]});
    const auto& q = c.segments[static_cast<std::size_t>(c.hit[k])];
    for (int a = 0; a < 4; ++a) {
      const auto i = static_cast<std::size_t>(q[static_cast<std::size_t>(a)]);
      const double w = c.hit_w[4 * k + static_cast<std::size_t>(a)];
      n.fcx[i] -= w * f[0];
      n.fcy[i] -= w * f[1];
      n.fcz[i] -= w * f[2];
    }
  }
  return active;
}

TiedInterface make_tie(Model& m, const std::string& name,
                       const std::vector<std::array<std::int32_t, 4>>& segments,
                       const std::vector<std::int32_t>& slaves, double tolerance, double& moved,
                       std::int32_t& unmatched) {
  // the contact search finds each slave's candidate segments within the tolerance
  SurfaceContact sc;
  sc.segments = segments;
  sc.slaves = slaves;
  sc.thickness = tolerance;
  surface_contact_search(m, sc);
  TiedInterface t;
  t.name = name;
  moved = 0.0;
  unmatched = 0;
  NodeStore& n = m.nodes;
  for (std::size_t k = 0; k < slaves.size(); ++k) {
    const Vec3<double> p = node_x(n, slaves[k]);
    QuadProjection best;
    std::int32_t best_seg = -1;
    for (std::int32_t j = sc.cand_ptr[k]; j < sc.cand_ptr[k + 1]; ++j) {
      const auto& q = segments[static_cast<std::size_t>(sc.cand[static_cast<std::size_t>(j)])];
      const Vec3<double> x[4] = {node_x(n, q[0]), node_x(n, q[1]), node_x(n, q[2]),
                                 node_x(n, q[3])};
      QuadProjection pr = project_on_quad(x, p);
      if (best_seg < 0 || pr.distance < best.distance) {
        best = pr;
        best_seg = sc.cand[static_cast<std::size_t>(j)];
      }
    }
    if (best_seg < 0 || best.distance > tolerance) {
      ++unmatched;
      continue;
    }
    const auto& q = segments[static_cast<std::size_t>(best_seg)];
    // a slave that is itself a node of its segment is already bonded (shared node)
    if (std::find(q.begin(), q.end(), slaves[k]) != q.end()) continue;
    t.slaves.push_back(slaves[k]);
    t.masters.push_back(q);
    t.weights.push_back({best.w[0], best.w[1], best.w[2], best.w[3]});
    moved = std::max(moved, best.distance);
    const auto s = static_cast<std::size_t>(slaves[k]);
    t.offsets.push_back({p.x - best.point.x, p.y - best.point.y, p.z - best.point.z});
    for (int a = 0; a < 4; ++a) {
      const auto i = static_cast<std::size_t>(q[static_cast<std::size_t>(a)]);
      n.mass[i] += best.w[a] * n.mass[s];
    }
    n.mass[s] = 0.0;
  }
  for (std::size_t i = 0; i < n.size(); ++i)
    n.inv_mass[i] = n.mass[i] > 0.0 ? 1.0 / n.mass[i] : 0.0;
  return t;
}

void tie_scatter_forces(Model& m) {
  NodeStore& n = m.nodes;
  for (const TiedInterface& t : m.ties)
    for (std::size_t k = 0; k < t.slaves.size(); ++k) {
      const auto s = static_cast<std::size_t>(t.slaves[k]);
      for (int a = 0; a < 4; ++a) {
        const auto i = static_cast<std::size_t>(t.masters[k][static_cast<std::size_t>(a)]);
        const double w = t.weights[k][static_cast<std::size_t>(a)];
        n.fx[i] += w * n.fx[s];
        n.fy[i] += w * n.fy[s];
        n.fz[i] += w * n.fz[s];
      }
      n.fx[s] = n.fy[s] = n.fz[s] = 0.0;
    }
}

void tie_gather(Model& m, bool positions) {
  NodeStore& n = m.nodes;
  for (const TiedInterface& t : m.ties)
    for (std::size_t k = 0; k < t.slaves.size(); ++k) {
      const auto s = static_cast<std::size_t>(t.slaves[k]);
      double v[3] = {0, 0, 0}, x[3] = {0, 0, 0};
      for (int a = 0; a < 4; ++a) {
        const auto i = static_cast<std::size_t>(t.masters[k][static_cast<std::size_t>(a)]);
        const double w = t.weights[k][static_cast<std::size_t>(a)];
        v[0] += w * n.vx[i];
        v[1] += w * n.vy[i];
        v[2] += w * n.vz[i];
        x[0] += w * n.x[i];
        x[1] += w * n.y[i];
        x[2] += w * n.z[i];
      }
      n.vx[s] = v[0];
      n.vy[s] = v[1];
      n.vz[s] = v[2];
      if (positions) {
        n.x[s] = x[0] + t.offsets[k][0];
        n.y[s] = x[1] + t.offsets[k][1];
        n.z[s] = x[2] + t.offsets[k][2];
      }
    }
}

PenetrationReport contact_penetrations(const Model& m, std::size_t ci, bool moves) {
  const RigidContact& c = m.contacts[ci];
  const RigidBody& b = m.rigid_bodies[static_cast<std::size_t>(c.body)];
  const Vec3<double> centre{b.x[0], b.x[1], b.x[2]};
  PenetrationReport r;
  for (std::int32_t j : c.nodes) {
    const auto i = static_cast<std::size_t>(j);
    Vec3<double> nrm;
    const Vec3<double> xs = c.particle_slaves ? particle_x(m.particles, j) : node_x(m.nodes, j);
    const double g = rigid_gap(b.shape, centre, xs, nrm) - c.thickness;
    if (!(g < -1e-9)) continue;
    ++r.count;
    if (-g > r.depth) {
      r.depth = -g;
      r.node = c.particle_slaves ? m.particles.ext_id[i] : m.nodes.ext_id[i];
    }
    if (moves) r.moves.push_back({j, {-g * nrm.x, -g * nrm.y, -g * nrm.z}});
  }
  return r;
}

PenetrationReport surface_contact_penetrations(Model& m, std::size_t ci, bool moves) {
  SurfaceContact& c = m.surface_contacts[ci];
  if (c.cand_ptr.size() != c.slaves.size() + 1) surface_contact_search(m, c);
  surface_contact_planes(m, c);
  PenetrationReport r;
  for (std::size_t k = 0; k < c.slaves.size(); ++k) {
    QuadProjection pr;
    if (select_segment(m, c, k, -1, pr) < 0) continue;
    const double pen = c.thickness - pr.gap;
    if (!(pen > 1e-9)) continue;
    ++r.count;
    if (pen > r.depth) {
      r.depth = pen;
      const auto i = static_cast<std::size_t>(c.slaves[k]);
      r.node = c.particle_slaves ? m.particles.ext_id[i] : m.nodes.ext_id[i];
    }
    if (moves)
      r.moves.push_back({c.slaves[k], {pen * pr.normal.x, pen * pr.normal.y, pen * pr.normal.z}});
  }
  return r;
}

std::vector<std::int32_t> contact_nodes(const Model& m) {
  std::vector<std::int32_t> out;
  for (const RigidContact& c : m.contacts)
    if (!c.particle_slaves) out.insert(out.end(), c.nodes.begin(), c.nodes.end());
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

void clear_contact_forces(Model& m, const std::vector<std::int32_t>& nodes) {
  NodeStore& n = m.nodes;
  for (std::int32_t j : nodes) {
    const auto i = static_cast<std::size_t>(j);
    n.fcx[i] = n.fcy[i] = n.fcz[i] = 0.0;
  }
}

void contact_chunk(Model& m, const ContactChunk& ch, double dt_k, double dt_prev,
                   ContactChunkResult& r) {
  r = ContactChunkResult{};
  RigidContact& c = m.contacts[static_cast<std::size_t>(ch.contact)];
  const RigidBody& b = m.rigid_bodies[static_cast<std::size_t>(c.body)];
  NodeStore& n = m.nodes;
  const Vec3<double> centre{b.x[0], b.x[1], b.x[2]};
  const Vec3<double> vb{b.v[0], b.v[1], b.v[2]};
  const double inv_dt2 = 1.0 / (dt_k * dt_k);
  for (std::uint32_t k = ch.begin; k < ch.end; ++k) {
    const std::int32_t j = c.nodes[k];
    const Vec3<double> xs = c.particle_slaves ? particle_x(m.particles, j) : node_x(n, j);
    Vec3<double> nrm;
    const double g = rigid_gap(b.shape, centre, xs, nrm) - c.thickness;
    double* ft = c.friction > 0.0 ? &c.ft[3 * k] : nullptr;
    if (!(g < 0.0)) {
      if (ft) ft[0] = ft[1] = ft[2] = 0.0;
      continue;
    }
    const double mass = slave_mass(m, c.particle_slaves, j);
    const double stiff = c.penalty * mass * inv_dt2;
    // approach velocity (v_{n-1/2}, relative to the body): damped only while closing
    const Vec3<double> vs = slave_v(m, c.particle_slaves, j);
    const Vec3<double> vrel = vs - vb;
    const double vn = dot(vrel, nrm);
    const double damp = c.damping > 0.0 ? c.damping * 2.0 * std::sqrt(stiff * mass) : 0.0;
    const double fn = stiff * (-g) - damp * std::min(vn, 0.0);
    Vec3<double> f = fn * nrm;
    if (ft) f = f + friction_force(ft, nrm, vrel, stiff, dt_prev, c.friction, fn);
    add_slave_force(m, c.particle_slaves, j, f);
    r.power += dot(f, vs);  // the slave's share; the body's is rigid_bodies_integrate's
    r.force[0] += f.x;
    r.force[1] += f.y;
    r.force[2] += f.z;
    ++r.active;
    r.max_penetration = std::max(r.max_penetration, -g);
  }
}

double contact_work_after(Model& m, const std::vector<std::int32_t>& nodes, double dt_next,
                          Executor* exec, int pass) {
  NodeStore& n = m.nodes;
  // fixed chunks, summed in order: the same bits on any number of threads
  constexpr std::size_t kChunk = 2048;
  const std::size_t nc = (nodes.size() + kChunk - 1) / kChunk;
  double part[64];
  std::vector<double> part_big(nc > 64 ? nc : 0);
  double* parts = nc > 64 ? part_big.data() : part;
  run_chunks(exec, pass, nodes.size(), kChunk, [&](std::size_t b, std::size_t e) {
    double w = 0.0;
    for (std::size_t k = b; k < e; ++k) {
      const auto i = static_cast<std::size_t>(nodes[k]);
      const double fx = n.fcx[i], fy = n.fcy[i], fz = n.fcz[i];
      if (fx == 0.0 && fy == 0.0 && fz == 0.0) continue;  // off contact: most of the surface
      w += fx * n.vx[i] + fy * n.vy[i] + fz * n.vz[i];
      n.fcx[i] = n.fcy[i] = n.fcz[i] = 0.0;  // used: zero again for the next contact pass
    }
    parts[b / kChunk] = w;
  });
  double w = 0.0;
  for (std::size_t c = 0; c < nc; ++c) w += parts[c];
  return 0.5 * dt_next * w;
}

}  // namespace blunt
