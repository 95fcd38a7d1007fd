// scenes/scene_spec.hpp -- a scene as plain data, in SI units: what io/scene_reader.cpp reads
// from a scene file and scenes/builder.cpp turns into a model, solver options and histories.
// Every item keeps where it was declared, so that later errors can name the file and line.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/history.hpp"
#include "kernels/bulk_viscosity.hpp"
#include "kernels/hourglass.hpp"
#include "engine/model.hpp"
#include "scenes/thorax.hpp"

namespace blunt {

struct SourceLoc {
  std::string file;
  int line = 0;
  std::string key;          // dotted key path, e.g. "parts.bar.material"
  std::string str() const;  // "file:line: key"
};

struct MaterialSpec {
  std::string name;
  std::string model = "elastic";  // elastic, johnson_cook, ogden, visco_ogden
  double density = 0.0;           // kg/m^3
  double young = 0.0;    // Pa; for the Ogden models the small-strain 2 mu0 (1 + nu)
  double poisson = 0.0;  // -; for the Ogden models from K and mu0
  MaterialParams params;          // the complete parameters, SI
  std::string library;            // the library entry it came from, if any
  std::string source;             // provenance of the values (citation)
  std::string assumption;         // values the project assumed, and why
  SourceLoc loc;
};

struct BlockSpec {
  std::array<double, 3> origin{};  // m
  std::array<double, 3> size{};    // m
  std::array<int, 3> divisions{};  // uniform cells (when not graded)
  // graded instead (first_cell > 0): cells growing by `growth` from the min or max end
  std::array<double, 3> first_cell{};  // m
  double growth = 1.0;
  std::array<bool, 3> from_max{};
};

struct MeshSpec {
  std::vector<std::int64_t> node_ids;
  std::vector<std::array<double, 3>> nodes;  // m
  std::vector<std::int64_t> hex_ids;
  std::vector<std::array<std::int64_t, 8>> hexes;  // node ids
  std::vector<std::int64_t> quad_ids;              // shell parts
  std::vector<std::array<std::int64_t, 4>> quads;  // node ids, counter-clockwise
};

// A flat plate of shells over origin + s edge1 + t edge2, s, t in [0, 1] (scenes/shapes.hpp).
struct PlateSpec {
  std::array<double, 3> origin{}, edge1{}, edge2{};  // m
  std::array<int, 2> divisions{};
};

// A shell part (kernels/shell4.hpp): its thickness and through-thickness points; the geometry is
// a plate, a mesh of quads, or the skin of an earlier hex part.
struct ShellSpec {
  double thickness = 0.0;  // m
  int points = 5;          // Gauss points through the thickness
  int failure_points = 0;  // Johnson-Cook: failed points that erode a shell (0: a majority)
  std::optional<PlateSpec> plate;
  int skin_of = -1;  // index into SceneSpec::parts: shells on its exterior faces, sharing nodes
};

struct PartSpec {
  std::string name;
  int material = -1;  // index into SceneSpec::materials
  std::optional<HourglassParams> hourglass;  // none: default_hourglass(material)
  BulkViscosity bulk;
  std::optional<BlockSpec> block;
  std::optional<MeshSpec> mesh;
  std::optional<ShellSpec> shell;  // a shell part (element = "shell")
  SourceLoc loc;
};

struct BoxSpec {
  std::array<double, 3> min{}, max{};  // m
};

struct NodeSetSpec {
  enum class Select { All, Face, Box, Ids };
  std::string name;
  std::vector<int> parts;  // empty: every part
  Select select = Select::All;
  int face_axis = 0;      // 0..2
  bool face_max = false;  // "x+" (true) or "x-" (false)
  BoxSpec box;
  std::vector<std::int64_t> ids;
  double tolerance = 0.0;  // m; 0: 1e-6 of the part's size
  SourceLoc loc;
};

struct ElementSetSpec {
  std::string name;
  std::vector<int> parts;
  std::optional<BoxSpec> box;  // element centroids inside; none: every element of the parts
  SourceLoc loc;
};

// v(x) = velocity + gradient (x - origin)
struct VelocityField {
  std::array<double, 3> velocity{};                 // m/s
  std::array<std::array<double, 3>, 3> gradient{};  // 1/s
  std::array<double, 3> origin{};                   // m
};

struct InitialVelocitySpec {
  int part = -1;  // one of part / node_set
  int node_set = -1;
  VelocityField field;
  SourceLoc loc;
};

struct BoundarySpec {
  int node_set = -1;
  bool fixed = true;
  std::uint8_t dofs = 0;
  VelocityField field;
  double ramp_time = 0.0;  // s
  std::uint8_t rot_dofs = 0;  // shell nodes: rotations held at zero about these axes
  SourceLoc loc;
};

struct HistorySpec {
  ProbeKind kind = ProbeKind::Displacement;
  int set = -1;  // node set, or element set for stress
  std::vector<int> components;
  SourceLoc loc;
};

struct RigidSpec {
  std::string name;
  int part = -1;                   // a rigid part (index into parts), or -1: an analytic shape
  RigidShape shape;                // kind, axis (unit), radius, half length, edge radius
  std::array<double, 3> centre{};  // m
  double mass = 0.0;               // kg (a rigid part: 0 = from its elements)
  std::array<double, 3> velocity{};  // m/s
  std::array<double, 3> omega{};     // rad/s (rigid parts)
  bool rotates = false;              // rigid parts: rotation allowed
  bool fixed = false;
  std::uint8_t free_dofs = 7;
  SourceLoc loc;
};

struct ContactSpec {
  int master = -1;                 // index into SceneSpec::rigid, or
  std::vector<int> master_parts;   // deformable master parts (node-to-segment contact)
  bool two_way = true;             // with master_parts: also their nodes on the slaves' faces
  std::vector<int> slave_parts;    // their exterior surface nodes
  int slave_node_set = -1;         // or a node set, or
  std::vector<int> slave_particles;  // SPH particle sets (indices into SceneSpec::particles)
  double penalty = 0.5;
  double thickness = 0.0;          // m
  double damping = 0.0;
  double friction = 0.0;  // Coulomb coefficient
  bool remove_penetration = false;  // move penetrating slave nodes onto the surface at t = 0
  std::string stiffness = "mass";   // node-to-segment: mass, element or max (SurfaceContact)
  double element_scale = 0.1;
  SourceLoc loc;
};

// SPH particles on a cubic lattice (scenes/particle_fill.hpp) filling a box or an ellipsoid,
// minus the volumes of parts (the lattice points inside their exterior surfaces).
struct ParticleSpec {
  std::string name;
  int material = -1;            // index into SceneSpec::materials (an elastic material)
  bool fluid = false;           // pressure only (no shear stiffness)
  double spacing = 0.0;         // lattice spacing dx, m
  double h_factor = 1.2;        // h = h_factor dx
  std::optional<BoxSpec> box;   // fill region: a box, or
  std::array<double, 3> centre{}, semi_axes{};  // an ellipsoid (semi_axes > 0)
  std::vector<int> minus_parts;  // parts whose volume is left empty
  std::vector<std::array<double, 3>> points;  // or explicit lattice points (a generated fill,
                                              // e.g. the thorax's mediastinum), m
  std::array<double, 3> velocity{};  // initial velocity, m/s
  SourceLoc loc;
};

// The SPH options (engine/sph.hpp, SphOptions), [sph].
struct SphSpec {
  std::string kernel = "cubic_spline";
  double alpha = 1.0, beta = 2.0;
  bool artificial_stress = true;
  bool gradient_correction = true;
  std::int64_t shepard_interval = 0;
  double cfl = 0.3;
  std::int64_t subcycles = 1;  // SphOptions::subcycles
};

struct TieSpec {
  std::vector<int> master_parts;
  std::vector<int> slave_parts;  // their exterior nodes, or
  int slave_node_set = -1;
  double tolerance = 1e-5;  // m, largest slave-to-surface distance that is bonded
  SourceLoc loc;
};

struct SceneSpec {
  std::string file;
  std::string text;  // the scene file as read (copied into run directories)
  std::string title;
  std::vector<std::string> warnings;  // from reading it (e.g. a keyword deck's unsupported keywords)
  std::vector<MaterialSpec> materials;
  std::vector<PartSpec> parts;
  std::vector<NodeSetSpec> node_sets;
  std::vector<ElementSetSpec> element_sets;
  std::vector<InitialVelocitySpec> initial_velocities;
  std::vector<BoundarySpec> boundaries;
  std::vector<HistorySpec> histories;
  std::vector<RigidSpec> rigid;
  std::vector<ContactSpec> contacts;
  std::vector<TieSpec> ties;
  std::vector<ParticleSpec> particles;
  SphSpec sph;
  double end_time = 0.0;  // s
  double dt_safety = 0.9;
  double dt_fixed = 0.0;  // s
  std::int64_t max_cycles = 0;
  double history_interval = 0.0;  // s; 0: end_time / 1000
  double field_interval = 0.0;    // s; 0: no field output (io/field_output.hpp)
  double checkpoint_interval = 0.0;  // s; 0: checkpoints only at the end, failure, interruption
  std::vector<std::string> field_parts;  // parts in the field output (empty: all)
  SourceLoc field_parts_loc;
  // the generated thorax of a [thorax] scene (io/thorax_scene.hpp): its landmarks, gauges and
  // anthropometry; null otherwise
  std::shared_ptr<const ThoraxModel> thorax;
};

struct BuiltScene {
  Model model;
  SolverOptions options;
  std::vector<HistoryProbe> probes;
  double history_interval = 0.0;  // s
  double field_interval = 0.0;    // s; 0: none
  std::vector<int> field_parts;   // indices into Registry::parts (empty: all)
};

// Builds the model of a scene. Errors (an empty node set, an inverted element) throw InputError
// naming the file, line and key of the item.
BuiltScene build_scene(const SceneSpec& spec);

}  // namespace blunt
