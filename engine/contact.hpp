// engine/contact.hpp -- the contact.rigid pass: penalty contact of slave nodes against analytic
// rigid bodies (RigidContact, RigidBody in engine/model.hpp), and the rigid bodies' time
// integration.
//
// Per slave node i at t_n: gap g = rigid_gap(body, x_i) - thickness (kernels/rigid_surface.hpp);
// where g < 0, f_i = (k (-g) - c min(v_n, 0)) n with k = penalty m_i / dt^2 and
// c = damping 2 sqrt(k m_i), v_n the normal velocity of the node relative to the body. The node
// alone on the body is a spring of stiffness k added to its element stiffness; with the element's
// own (k_e dt^2 / m <= ~1.6 at the Courant limit) stability asks penalty < ~2.4. The default 0.5
// keeps a margin and puts a 1-D bar's contact spring at ~0.3 of its end element's stiffness.
// The body takes -sum f_i. Forces go to NodeStore::fc (added by the nodal assembly).
//
// Determinism: contacts run one after another, each over fixed chunks of its (sorted) slave
// nodes, and every chunk writes only its own nodes and its own partial sums, reduced in chunk
// order. Energy: the work of the contact forces on nodes and bodies (the same trapezoid in time
// as the reactions' work) is the contact energy's negative; for frictionless, undamped contact
// it is the penalty springs' energy, returned to the bodies when they separate.
#pragma once

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "engine/executor.hpp"
#include "engine/model.hpp"

namespace blunt {

struct ContactChunk {
  int contact;
  std::uint32_t begin, end;  // indices into RigidContact::nodes
};

struct ContactChunkResult {
  double force[3] = {0, 0, 0};  // sum of the forces on the slave nodes, N
  std::int32_t active = 0;      // nodes in contact
  double max_penetration = 0.0; // m, the deepest -g
  double power = 0.0;           // sum of f . v over the slaves (v_{n-1/2}), W
};

inline constexpr std::uint32_t kContactChunk = 512;

std::vector<ContactChunk> make_contact_chunks(const Model& m);

// Nodes on the exterior surface of the given parts: on a hexahedron face that no other element
// of the model shares (so a face bonded to another part is not exterior), or of a shell.
// Sorted, unique.
std::vector<std::int32_t> exterior_nodes(const Model& m, const std::vector<int>& parts);

// Initial penetrations of a contact at the current positions: slave nodes closer to the master
// surface than the contact thickness by more than 1 nm (a surface placed exactly on a mesh is
// touching, not inside).
struct PenetrationReport {
  std::int32_t count = 0;
  double depth = 0.0;        // the deepest, m
  std::int64_t node = -1;    // external id of the deepest slave
  // with moves: (node index, dx, dy, dz) taking each penetrating slave to the surface + thickness
  std::vector<std::pair<std::int32_t, std::array<double, 3>>> moves;
};
PenetrationReport contact_penetrations(const Model& m, std::size_t c, bool moves = false);
// The same for node-to-segment contact c (its search is done first when it has not been).
PenetrationReport surface_contact_penetrations(Model& m, std::size_t c, bool moves = false);

// The exterior quadrilateral faces of the given parts, node order outward (counter-clockwise
// seen from outside); for shell parts each shell twice, once per side (ElementRef::group is then
// -1 - the shell group), at the offset of half the thickness from the mid-surface (`offsets`,
// 0 for hexahedron faces).
std::vector<std::array<std::int32_t, 4>> exterior_segments(
    const Model& m, const std::vector<int>& parts, std::vector<ElementRef>* elements = nullptr,
    std::vector<double>* offsets = nullptr);

// ---- node-to-segment contact between deformable parts (SurfaceContact) ----
//
// Search: segment bounding boxes inflated by thickness + margin are binned on a uniform grid
// (cell = the largest inflated box extent); each slave's candidates are the segments whose box
// holds it, not containing the slave itself, in ascending order. The search is redone when a
// node of the contact has moved more than margin / 2 since the last one, so no pair closer than
// the thickness is ever missed. margin defaults to half the mean segment edge.
// Segments of eroded elements (materials with erosion) take no part: an eroded element leaves
// the contact surface (the faces it uncovers do not join it yet).
// Narrow phase per slave (parallel over slave chunks): the closest point on each candidate
// (kernels/quad_projection.hpp); a candidate counts where the node projects into it (the closest
// point is the foot of the normal) with gap -(thickness + 2 margin) < g < thickness (a node far
// behind a face is on another side), and the deepest of those wins (ties: the lower index), so
// that a node pushed through a face near an edge is not taken by the side face it lies on.
// Just outside a segment (an eighth of the mean edge), a node through its plane still counts if
// it was on that segment in the last cycle (it slid over the free edge of the surface).
// Penalty k = penalty m_eff / dt^2, m_eff = min(m_s, median master node) / 2 (constant per
// slave and master part, so the contact force derives from a potential on each part); with
// several master parts the median is taken per part (SurfaceContact::segment_cap: a light part
// among heavy ones would otherwise get springs beyond its stability bound); damping on the
// approach velocity as for rigid contact. A slave whose penetration grows by more than its
// approach in the last step explains (a thick contact reaching over a segment's edge, a move to
// a deeper face of another part, a face uncovered by erosion) keeps the excess as its entry
// depth: the spring acts on the penetration beyond it, so it starts from zero force instead of
// releasing the depth as a blast.
// The forces are then scattered serially in slave order: f on the slave, -N_a f on the segment's
// nodes (deterministic; momentum is conserved to round-off).
void surface_contact_search(Model& m, SurfaceContact& c, Executor* exec = nullptr, int pass = -1);
// Fills SurfaceContact::segment_cap from the node masses (done by the first update_search).
void surface_contact_mass_caps(const Model& m, SurfaceContact& c);
// Redoes the search when needed; returns whether it did.
bool surface_contact_update_search(Model& m, SurfaceContact& c, Executor* exec = nullptr,
                                   int pass = -1);
// The planes of the candidate segments at the current positions (SurfaceContact::seg_plane):
// the cheap rejection of the narrow phase reads one 64-byte record per candidate instead of
// gathering its four nodes. Parallel over segment chunks; call after the search and before
// surface_contact_chunk in every cycle.
void surface_contact_planes(const Model& m, SurfaceContact& c, Executor* exec = nullptr,
                            int pass = -1);
// The same in two steps, for a caller that runs the planes of several contacts in one parallel
// pass: prepare (serial: the candidate segments after a new search), then the planes of
// c.cand_segs[begin, end) in chunks of kPlaneChunk.
inline constexpr std::size_t kPlaneChunk = 256;
void surface_contact_planes_prepare(SurfaceContact& c);
void surface_contact_planes_range(const Model& m, SurfaceContact& c, std::size_t begin,
                                  std::size_t end);
// Tests only: true makes the narrow phase's plane test (the cheap rejection on seg_plane) take
// its scalar loop for every candidate instead of the AVX-512 one, which must give the same bits
// (test Contact.PlaneTestLanesGiveTheScalarLoopsBits). Not for use while a solver steps on
// another thread.
extern bool g_contact_scalar_plane_test;
// Narrow phase of the active slaves c.active[begin, end) (those with candidates), on the planes
// of surface_contact_planes().
inline constexpr std::uint32_t kSurfaceChunk = 64;
inline constexpr std::size_t kSearchChunk = 1024;  // slaves, segments or nodes per search task
void surface_contact_chunk(Model& m, SurfaceContact& c, std::uint32_t begin, std::uint32_t end,
                           double dt_k, double dt_prev);
// Adds the chunk results to NodeStore::fc (serial, slave order); returns the active count, and
// adds the pairs' power f . (v_slave - v_point) (at v_{n-1/2}, W) to `power`.
std::int32_t surface_contact_scatter(Model& m, const SurfaceContact& c, double& max_pen,
                                     double& power);

// ---- tied interfaces ----
// Builds a tie: each slave node within `tolerance` of a master segment is bonded at its closest
// point, keeping its offset from it (TiedInterface); returns the tie and, in `moved`, the largest
// such offset (m). Slaves farther away are left free; `unmatched` counts them. The masses move
// to the master nodes.
TiedInterface make_tie(Model& m, const std::string& name,
                       const std::vector<std::array<std::int32_t, 4>>& segments,
                       const std::vector<std::int32_t>& slaves, double tolerance, double& moved,
                       std::int32_t& unmatched);
// f_a += w_a f_s, f_s = 0 for every tied slave (serial, fixed order), after the assembly.
void tie_scatter_forces(Model& m);
// v_s, x_s from the masters, after the integration (and at the start: velocities only).
void tie_gather(Model& m, bool positions);

// The slave nodes of all contacts, sorted, unique.
std::vector<std::int32_t> contact_nodes(const Model& m);

// Zeroes the contact forces of the slave nodes (before the contacts of a cycle accumulate).
void clear_contact_forces(Model& m, const std::vector<std::int32_t>& nodes);

// One chunk at t_n: adds its nodes' contact forces into NodeStore::fc. dt_k is the time step of
// the penalty stiffness (the solver's first stable step).
void contact_chunk(Model& m, const ContactChunk& c, double dt_k, double dt_prev,
                   ContactChunkResult& r);

// The work of the nodes' contact forces over [t_n, t_{n+1/2}] (after the nodal update); zeroes
// the forces, which the next cycle's contact passes accumulate again.
// Fixed chunks of nodes, in parallel through exec when given, summed in chunk order.
double contact_work_after(Model& m, const std::vector<std::int32_t>& nodes, double dt_next,
                          Executor* exec = nullptr, int pass = -1);

}  // namespace blunt
