// engine/model.hpp -- the component stores of a model: nodes, homogeneous hex groups, the
// registry of parts and sets, and the node->corner map used by the deterministic assembly.
//
// Layout (design.md Sec. 3): one aligned array per scalar component. A hex group holds the
// elements of one part (one material, one formulation, one hourglass setting); its arrays are
// padded to a multiple of 8 elements so that every SIMD lane load is aligned. Corner forces live
// in three global arrays; corner k of element e of group g is at g.corner_offset + k * g.num_pad +
// e.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "engine/aligned.hpp"
#include "engine/particles.hpp"
#include "engine/sph.hpp"
#include "kernels/hex8_element.hpp"
#include "kernels/materials/elastic.hpp"
#include "kernels/materials/johnson_cook.hpp"
#include "kernels/materials/ogden.hpp"
#include "kernels/materials/visco_ogden.hpp"
#include "kernels/rigid_surface.hpp"
#include "kernels/shell4.hpp"

namespace blunt {

// Index of the item named `name` in a vector of things with a `name` (parts, node sets,
// materials, ...), or -1.
template <class V>
int index_of_name(const V& v, const std::string& name) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (v[i].name == name) return static_cast<int>(i);
  return -1;
}


inline constexpr std::size_t kPad = 8;  // element arrays padded to this many entries

// kDofRigid marks a node of a rigid part: the node pass leaves it alone and its rigid body moves
// it (engine/rigid.hpp).
enum DofMask : std::uint8_t { kDofX = 1, kDofY = 2, kDofZ = 4, kDofAll = 7, kDofRigid = 8 };

struct NodeStore {
  AlignedVector<double> x, y, z;        // position, m
  AlignedVector<double> x0, y0, z0;     // initial position, m
  AlignedVector<double> vx, vy, vz;     // velocity at t_{n-1/2}, m/s
  AlignedVector<double> fx, fy, fz;     // assembled force at t_n, N
  AlignedVector<double> mass;           // lumped mass, kg
  AlignedVector<double> inv_mass;       // 1/mass, 0 for a massless node, 1/kg
  AlignedVector<double> vpx, vpy, vpz;  // prescribed velocity of constrained dofs, m/s
  AlignedVector<double> rx, ry, rz;     // reaction force at constrained dofs at t_n, N
  AlignedVector<double> fcx, fcy, fcz;  // contact force at t_n (zero off the contact surfaces), N
  std::vector<std::uint8_t> bc;         // constrained dof mask (DofMask bits)
  std::vector<std::int64_t> ext_id;     // stable external id

  std::size_t size() const { return x.size(); }
  void resize(std::size_t n);
};

using MaterialParams =
    std::variant<ElasticParams, JohnsonCookParams, OgdenParams, ViscoOgdenParams>;

// The default hourglass control of a part: the stiffness form (0.1) for the hyperelastic models
// (rubber-like parts carry slow, static loads that viscous hourglass forces do not resist;
// kernels/materials/ogden.hpp), the viscous form (0.1) otherwise.
HourglassParams default_hourglass(const MaterialParams& m);

struct HexGroup {
  int part = -1;  // index into Registry::parts
  // A rigid part's elements give it its shape, mass and contact surface only: they have no
  // chunks (no internal force, no time step) and no corner forces.
  bool rigid = false;
  MaterialParams material;
  HexControl control;  // bulk viscosity and hourglass settings (dt is set per cycle)
  std::size_t num_elem = 0;
  std::size_t num_pad = 0;  // num_elem rounded up to kPad
  std::size_t corner_offset = 0;
  std::array<AlignedVector<std::int32_t>, 8> conn;  // node index of corner k
  std::array<AlignedVector<double>, 6> sig;         // Cauchy stress xx yy zz xy yz zx, Pa
  std::array<AlignedVector<double>, 12> hgs;        // stiffness hourglass forces (4 modes x 3), N
  AlignedVector<double> e_int;                      // internal energy, J
  AlignedVector<double> e_hg;                       // hourglass energy, J
  AlignedVector<double> mass;                       // element mass, kg
  AlignedVector<double> vol;                        // current volume, m^3
  AlignedVector<double> vol0;                       // initial volume, m^3
  // Material state, MaterialState<Params>::count() values per element, interleaved by SIMD batch
  // (AoSoA: for elements [8b, 8b + 8), value i of lane l is at (b * state_count + i) * 8 + l), so
  // that a batch's whole state is one contiguous block: one memory stream, not one per value.
  AlignedVector<double> mat_state;
  int state_count = 0;
  int alive_state = -1;  // index of the alive flag, or -1
  double& state(int i, std::size_t e) { return mat_state[state_index(i, e)]; }
  double state(int i, std::size_t e) const { return mat_state[state_index(i, e)]; }
  std::size_t state_index(int i, std::size_t e) const {
    return ((e / kPad) * static_cast<std::size_t>(state_count) + static_cast<std::size_t>(i)) *
               kPad +
           e % kPad;
  }
  std::vector<std::int64_t> ext_id;                 // stable external id
};

// A homogeneous group of 4-node shells (kernels/shell4.hpp): the elements of one shell part
// (one material, elastic or Johnson-Cook, one thickness and control), padded to kPad. Corner k
// of element e: translational force at Model::cf*[corner_offset + k * num_pad + e], moment at
// RotationStore::cm*[rot_corner_offset + k * num_pad + e].
struct ShellGroup {
  int part = -1;  // index into Registry::parts
  MaterialParams material;
  ShellControl control;  // thickness, points, hourglass, moduli, state layout (dt set per cycle)
  std::size_t num_elem = 0;
  std::size_t num_pad = 0;
  std::size_t corner_offset = 0;
  std::size_t rot_corner_offset = 0;
  std::array<AlignedVector<std::int32_t>, 4> conn;   // node index of corner k
  std::array<AlignedVector<std::int32_t>, 4> rconn;  // rotational dof (RotationStore) of corner k
  AlignedVector<double> e_int;  // internal energy, J
  AlignedVector<double> e_hg;   // hourglass energy, J
  AlignedVector<double> mass;   // element mass rho t A0, kg
  AlignedVector<double> area;   // current area, m^2
  AlignedVector<double> area0;  // initial area, m^2
  // stresses and material state, control.layout.count values per element (kernels/shell4.hpp
  // ShellLayout), interleaved by SIMD batch as HexGroup::mat_state
  AlignedVector<double> state;
  double& at(int i, std::size_t e) { return state[state_index(i, e)]; }
  double at(int i, std::size_t e) const { return state[state_index(i, e)]; }
  std::size_t state_index(int i, std::size_t e) const {
    const auto count = static_cast<std::size_t>(control.layout.count);
    return ((e / kPad) * count + static_cast<std::size_t>(i)) * kPad + e % kPad;
  }
  bool alive(std::size_t e) const {
    return control.layout.alive < 0 || at(control.layout.alive, e) != 0.0;
  }
  std::vector<std::int64_t> ext_id;  // stable external id
};

// The rotational dofs of the nodes that belong to shells, in a compact list (ascending node
// index). Rotational inertia lumped per element corner as m_e / 4 alpha, alpha = max(t^2 / 12,
// A / 4) (kernels/shell4.hpp). Rotations have no prescribed values other than zero (`fixed`).
struct RotationStore {
  std::vector<std::int32_t> node;             // the model node of each dof set, ascending
  AlignedVector<double> wx, wy, wz;           // angular velocity at t_{n-1/2}, rad/s
  AlignedVector<double> mx, my, mz;           // assembled moment at t_n, N m
  AlignedVector<double> inertia, inv_inertia;  // kg m^2, 1/(kg m^2)
  std::vector<std::uint8_t> fixed;            // rotations held at zero (kDofX/Y/Z: global axes)
  AlignedVector<double> cmx, cmy, cmz;        // shell corner moments, N m
  std::vector<std::int32_t> corner_ptr;       // dof -> corner CSR offsets (size + 1)
  std::vector<std::int32_t> corner_index;     // flat corner-moment index, ascending
  std::size_t size() const { return node.size(); }
  // The dof set of model node i, or -1 (i is in no shell).
  int find(std::int32_t i) const;
};

struct Part {
  std::int64_t id = 0;
  std::string name;
  std::string material;             // material name as given in the scene
  std::vector<int> groups;          // indices into Model::groups (hexahedra)
  std::vector<int> shell_groups;    // indices into Model::shells (a shell part: no hexahedra)
  double thickness = 0.0;           // shell parts, m
  std::vector<std::int32_t> nodes;  // sorted, unique
  std::size_t num_elem = 0;
  double mass = 0.0;  // kg
};

struct NodeSet {
  std::string name;
  std::vector<std::int32_t> nodes;  // sorted, unique
};

struct ElementRef {
  int group;
  std::int32_t index;
};

struct ElementSet {
  std::string name;
  std::vector<ElementRef> elems;
};

struct Registry {
  std::vector<Part> parts;
  std::vector<NodeSet> node_sets;
  std::vector<ElementSet> element_sets;
  int find_part(const std::string& name) const;
  int find_node_set(const std::string& name) const;
  int find_element_set(const std::string& name) const;
};

// A prescribed-velocity boundary condition: its nodes, dofs and target values at full amplitude;
// the amplitude ramps linearly from 0 to 1 over ramp_time (0: applied at once).
struct VelocityBC {
  std::string name;
  std::vector<std::int32_t> nodes;
  std::uint8_t dofs = 0;
  std::vector<double> vx, vy, vz;  // per node, m/s
  double ramp_time = 0.0;          // s
  std::uint8_t rot_dofs = 0;       // rotations held at zero about these global axes (shell nodes)
};

// A rigid body: an analytic shape (kernels/rigid_surface.hpp; an impactor or a wall, which
// translates only), or a rigid part of hexahedra (part >= 0; engine/rigid.hpp), which also
// rotates unless told not to. `fixed` bodies do not move.
struct RigidBody {
  std::string name;
  RigidShape shape;
  double mass = 0.0;                 // kg (unused when fixed)
  std::array<double, 3> x{};         // centre (of mass, for a part) at t_n, m
  std::array<double, 3> v{};         // velocity at t_{n-1/2}, m/s
  std::array<double, 3> force{};     // resultant force on the body at t_n, N
  std::array<double, 3> accel{};     // acceleration at t_n, m/s^2
  bool fixed = false;
  std::uint8_t free_dofs = kDofAll;  // translations the body may take (DofMask bits)
  // rigid parts
  int part = -1;                       // index into Registry::parts, or -1 (analytic)
  bool rotates = false;                // false: translation only
  std::vector<std::int32_t> nodes;     // the part's nodes, sorted
  std::vector<double> r0;              // their offsets from the centre at t_0, m (3 each)
  std::array<double, 9> inertia0{};    // inertia tensor about the centre at t_0, kg m^2
  std::array<double, 9> rot{1, 0, 0, 0, 1, 0, 0, 0, 1};  // rotation since t_0 at t_n (row-major)
  std::array<double, 3> omega{};       // angular velocity at t_{n-1/2}, rad/s
  std::array<double, 3> ang_mom{};     // angular momentum about the centre at t_{n-1/2}, kg m^2/s
  std::array<double, 3> torque{};      // resultant moment about the centre at t_n, N m
};

// Penalty contact of slave nodes against a rigid body's surface (node-to-surface, frictionless):
// a node closer than `thickness` to the surface (or inside it) is pushed out along the normal by
// f = k (thickness - gap), k = penalty * m_node / dt^2, plus an optional damping force
// c v_n with c = damping * 2 sqrt(k m_node) on the approach velocity; the body takes -f.
struct RigidContact {
  std::string name;
  int body = -1;                     // index into Model::rigid_bodies
  std::vector<std::int32_t> nodes;   // slave nodes, sorted, unique
  double penalty = 0.5;              // dimensionless; see engine/contact.hpp for the bound
  double thickness = 0.0;            // m
  double damping = 0.0;              // fraction of critical
  bool particle_slaves = false;      // nodes are SPH particles (Model::particles), not nodes
  double friction = 0.0;             // Coulomb coefficient (engine/contact.cpp, friction_force)
  std::vector<double> ft;            // stored friction force per node (3 each), N
};

// Penalty node-to-segment contact between deformable parts: slave nodes against the exterior
// quadrilateral segments of master parts (engine/contact.hpp). The search state (candidates per
// slave, rebuilt on a displacement criterion) and the per-slave results live here too.
struct SurfaceContact {
  std::string name;
  std::vector<std::array<std::int32_t, 4>> segments;  // master segments, outward
  std::vector<ElementRef> segment_elements;           // the element each segment bounds
                                                      // (group < 0: shell group -group - 1)
  // per segment, the distance of its face from it (a shell's half thickness: its segments are
  // the mid-surface, once per side); empty: 0 (hexahedron faces)
  std::vector<double> segment_offset;
  std::vector<std::int32_t> slaves;                   // sorted, unique
  bool particle_slaves = false;  // slaves are SPH particles (Model::particles), not nodes
  // Penalty stiffness: Mass, k = penalty m_eff / dt0^2 (engine/contact.hpp); Element, k =
  // element_scale K A^2 / V of the segment's element (bulk modulus K, face area A, volume V);
  // Max, the larger of the two. Element stiffness is capped at 2 m_eff / dt0^2 (stability).
  enum class Stiffness { Mass, Element, Max } stiffness = Stiffness::Mass;
  double element_scale = 0.1;      // LS-DYNA's default scale factor for K A^2 / V
  std::vector<double> k_element;   // per segment, N/m (computed at the first search)
  double penalty = 0.5;
  double thickness = 0.0;  // m (for particle slaves: including their radius)
  double damping = 0.0;    // fraction of critical
  double friction = 0.0;   // Coulomb coefficient
  std::vector<double> ft;  // stored friction force per slave (3 each), N
  // search
  double margin = 0.0;                       // m, search distance beyond the thickness
  double master_mass = 0.0;                  // kg, median master node mass (penalty cap)
  // the cap per segment: the median node mass of the segment's part (of all master nodes when
  // the masters are one part), so that a light part among heavy ones (cartilage among muscle)
  // keeps a stable penalty; derived from the masses (engine/contact.hpp)
  std::vector<double> segment_cap;
  std::vector<std::int32_t> cand_ptr, cand;  // candidate segments per slave (CSR, ascending)
  // the plane of each candidate segment at the current positions, 8 values per segment
  // (centroid, unit normal of the diagonals, warp, face offset; engine/contact.hpp,
  // surface_contact_planes), and the segments that are candidates, ascending (rebuilt after
  // every search: cand_segs_stale)
  AlignedVector<double> seg_plane;
  std::vector<std::int32_t> cand_segs;
  bool cand_segs_stale = true;
  std::vector<std::uint8_t> seg_mark;  // scratch of that build
  std::vector<std::int32_t> active;          // the slaves (positions k) with a candidate
  std::vector<std::int32_t> involved;        // slave and segment nodes, sorted, unique
  std::vector<double> ref;                   // their positions at the last search (3 each)
  std::vector<double> slave_ref;             // particle slaves' positions then (3 each)
  std::int64_t searches = 0;
  // A bound on any node's displacement since the last search (m), summed by the solver from the
  // largest nodal speed of each step: below half the margin no node can have moved enough to need
  // a new search, and the exact check is skipped (the same decisions, less work). Infinite:
  // unknown (before the first search, after a restart), so the exact check runs.
  double drift = std::numeric_limits<double>::infinity();
  // search buffers, kept between searches so that a search in the time loop allocates nothing
  // once they have grown to size
  std::vector<std::array<double, 6>> boxes;
  std::vector<std::array<std::int32_t, 6>> box_cells;  // each box's cell range x0 y0 z0 x1 y1 z1
  std::vector<std::array<double, 6>> chunk_bounds;     // per box chunk: min xyz, max xyz
  std::vector<double> seg_extent, scratch_d;
  std::vector<std::int32_t> cell_start, cell_seg;  // segments per grid cell (CSR)
  std::vector<std::int32_t> scratch;
  std::vector<std::vector<std::int32_t>> chunk_cand;  // candidates found by each search task
  std::vector<std::uint8_t> moved;                    // per task: a node moved far enough
  // per-slave result of the last cycle
  std::vector<std::int32_t> hit;  // segment, or -1
  std::vector<double> hit_w;      // 4 weights per slave
  std::vector<double> hit_f;      // force on the slave, 3 per slave, N
  std::vector<double> hit_pen;    // penetration beyond the thickness (thickness - gap), m
  std::vector<double> hit_pen0;   // entry depth, not resisted (engine/contact.cpp), m
  std::vector<double> hit_power;  // f . (v_slave - v_point) at v_{n-1/2}, W (this cycle's only)
};

// A tied interface: slave nodes bonded to master segments at their initial projection
// (engine/contact.hpp): x_s = sum_a w_a x_a + d_s, v_s = sum_a w_a v_a, with d_s the slave's
// initial offset from its projection (a gap within the tie's tolerance is kept, not closed, so
// that bonding two meshes a little apart does not distort their elements); the slave's mass and
// force belong to the master nodes (m_a += w_a m_s, f_a += w_a f_s), so momentum is conserved.
struct TiedInterface {
  std::string name;
  std::vector<std::int32_t> slaves;
  std::vector<std::array<std::int32_t, 4>> masters;  // the segment of each slave
  std::vector<std::array<double, 4>> weights;        // N_a at its projection
  std::vector<std::array<double, 3>> offsets;        // d_s, m
};

// A slice of one group processed as one task; begin is a multiple of kPad.
struct HexChunk {
  int group;
  std::uint32_t begin, end;
};
struct ShellChunk {
  int group;  // index into Model::shells
  std::uint32_t begin, end;
};

struct Model {
  NodeStore nodes;
  std::vector<HexGroup> groups;
  Registry registry;
  std::vector<VelocityBC> velocity_bcs;
  std::vector<RigidBody> rigid_bodies;
  std::vector<RigidContact> contacts;
  std::vector<SurfaceContact> surface_contacts;
  std::vector<TiedInterface> ties;
  ParticleStore particles;                 // SPH particles (engine/sph.hpp)
  std::vector<SphMaterial> sph_materials;  // by ParticleStore::material
  SphOptions sph_options;
  AlignedVector<double> pcx, pcy, pcz;     // contact force on each particle at t_n, N

  AlignedVector<double> cfx, cfy, cfz;     // corner forces, N
  std::vector<std::int32_t> corner_ptr;    // node -> corner CSR offsets (size nodes + 1)
  std::vector<std::int32_t> corner_index;  // flat corner-force index, in ascending order
  std::vector<HexChunk> hex_chunks;
  std::size_t num_node_chunks = 0;
  // shells (empty without): groups, rotational dofs, tasks
  std::vector<ShellGroup> shells;
  RotationStore rot;
  std::vector<ShellChunk> shell_chunks;
  std::size_t num_rot_chunks = 0;

  static constexpr std::uint32_t kHexChunk = 128;   // elements per task
  static constexpr std::uint32_t kNodeChunk = 512;  // nodes per task
  static constexpr std::uint32_t kShellChunk = 128;  // shells per task
  static constexpr std::uint32_t kRotChunk = 512;    // rotational dof sets per task

  std::size_t num_elements() const;  // hexahedra and shells
  std::size_t num_shells() const;
  std::size_t num_nodes() const { return nodes.size(); }
  // Element external id and part name, for messages.
  std::string describe_element(int group, std::size_t index) const;
  std::string describe_shell(int group, std::size_t index) const;
};

// Builds a model: nodes, parts with their material and control, hexahedra. build() checks every
// element (positive volume), lumps the mass, sets up groups, the corner map and the chunks.
class ModelBuilder {
 public:
  std::int32_t add_node(double x, double y, double z, std::int64_t ext_id = -1);
  int add_part(const std::string& name, const std::string& material_name,
               const MaterialParams& material, const HexControl& control);
  void add_hex(int part, const std::array<std::int32_t, 8>& conn, std::int64_t ext_id = -1);
  // A part of 4-node shells (kernels/shell4.hpp): control gives the thickness (m), the points
  // through the thickness, the hourglass control, the shear factor and the failed points that
  // erode; build() derives the moduli and the state layout. Elastic and Johnson-Cook materials.
  int add_shell_part(const std::string& name, const std::string& material_name,
                     const MaterialParams& material, const ShellControl& control);
  // A shell, nodes counter-clockwise about its normal (a convex quadrilateral).
  void add_shell(int part, const std::array<std::int32_t, 4>& conn, std::int64_t ext_id = -1);
  bool is_shell_part(int part) const { return parts_[static_cast<std::size_t>(part)].shell; }
  const std::vector<std::array<std::int32_t, 4>>& part_shells(int part) const {
    return shells_[static_cast<std::size_t>(part)];
  }
  // Declares a part rigid (HexGroup::rigid); make_rigid_part_body (engine/rigid.hpp) then makes
  // its body.
  void set_rigid(int part) { parts_[static_cast<std::size_t>(part)].rigid = true; }
  std::size_t num_nodes() const { return px_.size(); }
  // Moves node i (m), e.g. out of an initial penetration.
  void move_node(std::int32_t i, double dx, double dy, double dz) {
    px_[static_cast<std::size_t>(i)] += dx;
    py_[static_cast<std::size_t>(i)] += dy;
    pz_[static_cast<std::size_t>(i)] += dz;
  }
  const std::vector<std::array<std::int32_t, 8>>& part_hexes(int part) const {
    return hexes_[static_cast<std::size_t>(part)];
  }
  Model build();

 private:
  std::vector<double> px_, py_, pz_;
  std::vector<std::int64_t> node_ids_;
  struct PartDef {
    std::string name, material_name;
    MaterialParams material;
    HexControl control;
    bool rigid = false;
    bool shell = false;
    ShellControl shell_control;
  };
  std::vector<PartDef> parts_;
  std::vector<std::vector<std::array<std::int32_t, 8>>> hexes_;
  std::vector<std::vector<std::int64_t>> hex_ids_;
  std::vector<std::vector<std::array<std::int32_t, 4>>> shells_;
  std::vector<std::vector<std::int64_t>> shell_ids_;
  void build_shells(Model& m, std::size_t p, Part& part);
  void build_rotations(Model& m);
  std::int64_t next_elem_id_ = 1;
};

}  // namespace blunt
