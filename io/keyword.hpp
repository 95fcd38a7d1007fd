// io/keyword.hpp -- LS-DYNA keyword decks (issue 6, sections 4 and 5): a reader into plain data in
// SI units (KeywordDeck), its conversion into a SceneSpec, and the export of a built model.
//
// Reading (io/keyword_reader.cpp). Each keyword opens with '*' in column 1; '$' in column 1 is a
// comment. A data line is free format when it holds a comma (fields separated by commas, a blank
// field takes the default), else fixed-column: the standard widths of each card (8, 10 or 16
// characters: *NODE is 8/16/16/16/8/8, elements 8, most other cards 10). "*KEYWORD LONG=Y" makes
// every field 20 characters wide (LONG=S or N: standard), "*KEYWORD I10=Y" widens fields narrower
// than 10 to 10; a '+' after a keyword name ("*NODE +") reads that keyword in long format, '-' in
// standard and '%' in I10 format. "_TITLE" keywords start with a title card; "_ID" contacts and
// boundary conditions with an ID card. *INCLUDE names files relative to the including file. The
// deck's numbers are in the unit system the user declares (KeywordOptions::units, io/units.hpp:
// "SI", "mm-ms-kg" = mm, ms, kg, kN, GPa, "mm-s-t" = mm, s, tonne, N, MPa, "mm-ms-g") and are
// converted to SI on reading (temperatures are kelvin in every system). The units of these
// systems are powers of ten of SI units, so the conversion shifts the decimal exponent of the
// number as written: "7.85e-6" kg/mm^3 becomes exactly the double nearest 7850 kg/m^3 (a scene
// file's bare numbers are multiplied by the scale instead, which can differ in the last bit).
//
// Malformed input (a bad number, a required field left blank or a line too short for it, an
// element on a missing node, a duplicate id, a missing include file, a reference to an undefined
// part, set, section, material or curve) throws InputError "file:line:column: error: *KEYWORD:
// FIELD: message". A keyword outside the supported subset is skipped with a warning naming its
// file and line (KeywordOptions::strict: an InputError instead).
//
// Supported: *KEYWORD, *END, *TITLE, *COMMENT, *INCLUDE, *NODE, *ELEMENT_SOLID (one-card and
// two-card forms), *ELEMENT_SHELL, *ELEMENT_SPH, *PART, *SECTION_SOLID/_SHELL/_SPH, *MAT_ELASTIC
// (*MAT_001), *MAT_JOHNSON_COOK (*MAT_015), *MAT_OGDEN_RUBBER (*MAT_077_O), *MAT_RIGID (*MAT_020),
// *EOS_LINEAR_POLYNOMIAL (*EOS_001), *EOS_GRUNEISEN (*EOS_004), *SET_NODE(_LIST), *SET_PART(_LIST),
// *SET_SEGMENT, *BOUNDARY_SPC_NODE/_SET, *BOUNDARY_PRESCRIBED_MOTION_NODE/_SET, *DEFINE_CURVE,
// *INITIAL_VELOCITY, *INITIAL_VELOCITY_NODE, *INITIAL_VELOCITY_GENERATION, *CONTACT_AUTOMATIC_
// SURFACE_TO_SURFACE, _NODES_TO_SURFACE, _SINGLE_SURFACE, *CONTACT_TIED_NODES_TO_SURFACE,
// _SURFACE_TO_SURFACE, *CONTROL_TERMINATION, *CONTROL_TIMESTEP, *CONTROL_HOURGLASS,
// *CONTROL_BULK_VISCOSITY, *HOURGLASS.
//
// Conversion (io/keyword_scene.cpp, deck_to_scene) and export (io/keyword_writer.cpp,
// write_keyword): see the comments at the functions below.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "scenes/scene_spec.hpp"

namespace blunt {

struct KeywordOptions {
  std::string units = "SI";  // unit system of the deck's numbers (io/units.hpp)
  bool strict = false;       // unsupported keywords are errors instead of warnings
};

// Where an item was read: index into KeywordDeck::files, 1-based line and column.
struct DeckSrc {
  std::int32_t file = 0;
  std::int32_t line = 0;
  std::int32_t col = 0;
};

// A reference to another item by its id, with the place of the field that holds it.
struct DeckRef {
  std::int64_t id = 0;
  DeckSrc src;
};

struct DeckNode {
  std::int64_t id = 0;
  std::array<double, 3> x{};  // m
  int tc = 0;                 // translational constraint 0..7 (1 x, 2 y, 3 z, 4 xy, 5 yz, 6 zx, 7 xyz)
  DeckSrc src;
};

struct DeckSolid {
  std::int64_t id = 0;
  DeckRef part;
  std::array<DeckRef, 8> nodes;
  DeckSrc src;
};

struct DeckShell {
  std::int64_t id = 0;
  DeckRef part;
  std::array<DeckRef, 4> nodes;
  DeckSrc src;
};

struct DeckSph {  // kept for the SPH import to come
  DeckRef node;
  DeckRef part;
  double mass = 0.0;  // kg
  DeckSrc src;
};

struct DeckPart {
  std::int64_t id = 0;
  std::string title;
  DeckRef section, material, eos, hourglass;  // id 0: none
  DeckSrc src;
};

struct DeckSection {
  enum class Kind { Solid, Shell, Sph };
  Kind kind = Kind::Solid;
  std::int64_t id = 0;
  std::string title;
  int elform = 1;
  std::array<double, 4> thickness{};  // shell, m
  int nip = 2;                        // shell: points through the thickness (0: LS-DYNA's 2)
  double cslh = 1.2, hmin = 0.2, hmax = 2.0, sphini = 0.0;  // SPH (sphini in m)
  DeckSrc src;
};

struct DeckMaterial {
  enum class Kind { Elastic, JohnsonCook, Ogden, Rigid };
  Kind kind = Kind::Elastic;
  std::int64_t id = 0;
  std::string title;
  double density = 0.0;  // kg/m^3
  double young = 0.0;    // Pa (Johnson-Cook: for shells in LS-DYNA; 0 = not given)
  double poisson = 0.0;
  bool has_young = false, has_poisson = false;
  // Johnson-Cook (*MAT_015): (A + B eps^n)(1 + C ln(rate / EPSO))(1 - T*^M)
  double shear = 0.0, a = 0.0, b = 0.0, n = 1.0, c = 0.0, m = 1.0;  // G, A, B in Pa
  double t_melt = 0.0, t_room = 0.0;   // K
  double rate0 = 1.0;                  // EPSO, 1/s
  double cp = 0.0;                     // J/(kg K)
  std::array<double, 5> d{};           // failure parameters D1..D5
  // Ogden (*MAT_077_O): W = sum mu_i / alpha_i (lb1^a_i + lb2^a_i + lb3^a_i - 3) + U(J)
  int terms = 0;
  std::array<double, 8> mu{}, alpha{};  // mu in Pa
  std::vector<std::array<double, 2>> visco;  // (G_i Pa, beta_i 1/s): G(t) = sum G_i exp(-beta_i t)
  // rigid (*MAT_020): CMO, CON1, CON2
  int cmo = 0, con1 = 0, con2 = 0;
  DeckSrc src;
};

struct DeckEos {
  enum class Kind { LinearPolynomial, Gruneisen };
  Kind kind = Kind::LinearPolynomial;
  std::int64_t id = 0;
  std::string title;
  std::array<double, 7> c{};  // linear polynomial C0..C6, Pa (C4, C5 dimensionless)
  double sound_speed = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0, gamma0 = 0.0, a = 0.0;  // Gruneisen
  double e0 = 0.0, v0 = 1.0;
  DeckSrc src;
};

struct DeckHourglass {
  std::int64_t id = 0;
  std::string title;
  int ihq = 0;
  double qm = 0.1;
  double q1 = 1.5, q2 = 0.06;  // quadratic and linear bulk viscosity
  bool has_q1 = false, has_q2 = false;
  DeckSrc src;
};

struct DeckSet {  // node or part list
  std::int64_t id = 0;
  std::string title;
  std::vector<DeckRef> items;
  DeckSrc src;
};

struct DeckSegmentSet {
  std::int64_t id = 0;
  std::string title;
  std::vector<std::array<DeckRef, 4>> segments;
  DeckSrc src;
};

struct DeckSpc {
  bool set = false;  // target is a node set, else a node
  DeckRef target;
  int cid = 0;
  std::uint8_t dofs = 0;  // bits 0-2 translations x y z, 3-5 rotations
  std::int64_t id = 0;    // _ID option
  std::string heading;
  DeckSrc src;
};

struct DeckCurve {
  std::int64_t id = 0;
  std::string title;
  double sfa = 1.0, sfo = 1.0, offa = 0.0, offo = 0.0;
  std::vector<std::array<double, 2>> points;  // as written (units depend on the use)
  DeckSrc src;
};

struct DeckPrescribedMotion {
  bool set = false;
  DeckRef target;
  int dof = 0;  // 1 x, 2 y, 3 z (others unsupported)
  int vad = 0;  // 0 velocity (others unsupported)
  DeckRef curve;
  double sf = 1.0;  // SI velocity for vad 0
  double death = 0.0, birth = 0.0;  // s (death 0: never)
  std::int64_t id = 0;
  std::string heading;
  DeckSrc src;
};

struct DeckInitialVelocity {
  DeckRef node_set;  // 0: all nodes
  DeckRef exempt;    // NSIDEX, 0: none
  int boxid = 0, irigid = 0, icid = 0;
  std::array<double, 3> v{}, v_exempt{};  // m/s (rotational velocities are not used by solids)
  DeckSrc src;
};

struct DeckNodeVelocity {  // *INITIAL_VELOCITY_NODE
  DeckRef node;
  std::array<double, 3> v{};
  DeckSrc src;
};

struct DeckVelocityGeneration {
  std::int64_t id = 0;
  int styp = 2;  // 1 part set, 2 part, 3 node set
  DeckRef target;
  double omega = 0.0;  // rad/s about the axis
  std::array<double, 3> v{}, centre{}, axis{};
  int icid = 0, irigid = 0;
  DeckSrc src;
};

struct DeckContact {
  enum class Kind {
    SurfaceToSurface,      // *CONTACT_AUTOMATIC_SURFACE_TO_SURFACE
    NodesToSurface,        // *CONTACT_AUTOMATIC_NODES_TO_SURFACE
    SingleSurface,         // *CONTACT_AUTOMATIC_SINGLE_SURFACE
    TiedNodesToSurface,    // *CONTACT_TIED_NODES_TO_SURFACE
    TiedSurfaceToSurface,  // *CONTACT_TIED_SURFACE_TO_SURFACE
  };
  Kind kind = Kind::SurfaceToSurface;
  std::int64_t id = 0;
  std::string heading;
  DeckRef slave, master;  // SSID, MSID
  int sstyp = 0, mstyp = 0;  // 0 segment set, 2 part set, 3 part, 4 node set, 5 all
  int sboxid = 0, mboxid = 0;
  double fs = 0.0, fd = 0.0, vdc = 0.0;  // friction, viscous damping (% of critical)
  double birth = 0.0, death = 1e20;      // s
  double sfs = 1.0, sfm = 1.0, sst = 0.0, mst = 0.0;  // penalty scales; thicknesses in m
  bool has_card_a = false;
  int soft = 0;
  double sofscl = 0.1;
  DeckSrc src;
};

struct KeywordDeck {
  std::vector<std::string> files;  // [0] the main file, then the included ones
  std::string units;               // the declared unit system
  std::string title;               // *TITLE
  std::vector<DeckNode> nodes;
  std::vector<DeckSolid> solids;
  std::vector<DeckShell> shells;
  std::vector<DeckSph> sph;
  std::vector<DeckPart> parts;
  std::vector<DeckSection> sections;
  std::vector<DeckMaterial> materials;
  std::vector<DeckEos> eos;
  std::vector<DeckHourglass> hourglasses;
  std::vector<DeckSet> node_sets, part_sets;
  std::vector<DeckSegmentSet> segment_sets;
  std::vector<DeckSpc> spcs;
  std::vector<DeckCurve> curves;
  std::vector<DeckPrescribedMotion> motions;
  std::vector<DeckInitialVelocity> initial_velocities;
  std::vector<DeckNodeVelocity> node_velocities;
  std::vector<DeckVelocityGeneration> velocity_generations;
  std::vector<DeckContact> contacts;
  // controls (set when the keyword is present)
  std::optional<double> end_time;       // s
  std::int64_t end_cycle = 0;
  std::optional<double> dt_safety;      // TSSFAC
  double dt_init = 0.0;                 // s
  std::optional<std::array<double, 2>> control_hourglass;  // IHQ, QH
  std::optional<std::array<double, 2>> control_bulk;       // Q1 (quadratic), Q2 (linear)
  DeckSrc termination_src, timestep_src, hourglass_src;
  std::vector<std::string> warnings;  // "file:line: warning: ..."

  // "file:line:col" of a place in the deck.
  std::string where(const DeckSrc& s) const;
};

// Reads a deck (and its includes). Throws InputError as described above.
KeywordDeck read_keyword_file(const std::string& path, const KeywordOptions& options = {});
// Same from text; `name` stands for the file in messages, and includes are relative to it.
KeywordDeck read_keyword_string(const std::string& text, const std::string& name,
                                const KeywordOptions& options = {});

// Appends the deck's model to a scene (indices continue after the scene's own items):
// - one MaterialSpec per material and equation of state used by a part with solid elements
//   (elastic from RO, E, PR; Johnson-Cook with G, A, B, N, C, M, TM, TR, EPSO, CP and the bulk
//   modulus of its *EOS_LINEAR_POLYNOMIAL (C1) or *EOS_GRUNEISEN (rho0 C^2), failure strain D1;
//   Ogden with MU/ALPHA and the bulk modulus from PR, its viscoelastic G_i, BETA_i as a Prony
//   series of the small-strain equivalent; *MAT_RIGID as an elastic material plus a RigidSpec
//   with the constraints of CMO = 1, CON1, CON2);
// - one PartSpec per *PART with solid elements, with a MeshSpec of its hexahedra and of the nodes
//   it is the first part (in *PART order) to use (the builder resolves node ids across parts);
//   its hourglass control from *HOURGLASS (IHQ 1-3 viscous, 4-5 stiffness, 6-10 stiffness with a
//   warning; coefficient QM; Q1, Q2 the bulk viscosity) or *CONTROL_HOURGLASS;
// - node sets (*SET_NODE_LIST, and sets made for *NODE TC, *BOUNDARY_SPC_NODE, slave segment
//   sets and *INITIAL_VELOCITY with NSIDEX or NSID = 0); fixed boundaries (*BOUNDARY_SPC_*, TC);
//   prescribed velocities (*BOUNDARY_PRESCRIBED_MOTION_* with VAD = 0 and a ramp-then-constant
//   curve); initial velocities (*INITIAL_VELOCITY, _NODE, _GENERATION with OMEGA as a rotation
//   field; on a rigid part: the body's velocity);
// - contacts: AUTOMATIC_SURFACE_TO_SURFACE -> ContactSpec master_parts/slave_parts, two_way;
//   AUTOMATIC_NODES_TO_SURFACE -> one way, slave_node_set or slave_parts; FS -> friction, VDC ->
//   damping, SST, MST -> thickness (SST + MST) / 2; the penalty as LS-DYNA's: SOFT = 0 ->
//   "element" stiffness K A^2 / V with element_scale 0.1 SFS (SLSFAC 0.1), card A SOFT = 1 ->
//   "max" of that and SOFSCL m / dt^2 (penalty SOFSCL), "mass" when SFS <= 1e-6; a master
//   segment set becomes the parts that carry its segments (warning), a slave segment set its nodes;
//   TIED_* -> TieSpec (tolerance max(SST, MST), or blunt's 1e-5 m);
// - end time and max cycles (*CONTROL_TERMINATION), dt safety (TSSFAC), the title.
// - parts of *ELEMENT_SHELL quads with a *SECTION_SHELL -> shell parts (thickness T1, NIP points,
//   elastic or Johnson-Cook; triangles are refused);
// Warnings (appended to `warnings` when given): SPH elements (kept in the deck, not
// converted), single-surface contact (not supported by blunt: skipped), ignored options.
void deck_to_scene(const KeywordDeck& deck, SceneSpec& spec,
                   std::vector<std::string>* warnings = nullptr);

// Writes a built model and its scene as a keyword deck in the given unit system, in fixed format,
// atomically (a temporary file renamed over `path`). Numbers take the fewest digits that read
// back to the same double; a keyword whose values do not all fit the standard field widths is
// written in long format ("*NODE +", 20 characters). A double that needs 17 digits with a sign
// and an exponent does not fit 20 characters (in SI, -0.0020000000000000018 m): it is rounded to
// 16 digits there; in millimetres the same coordinate fits. The slave nodes of ties are written
// where the tie projected them.
// Written: *NODE, *ELEMENT_SOLID, *PART, one *SECTION_SOLID (ELFORM 1), *MAT_ELASTIC,
// *MAT_JOHNSON_COOK + *EOS_LINEAR_POLYNOMIAL (C1 = K), *MAT_OGDEN_RUBBER (the Ogden terms; a
// visco-Ogden material as its small-strain viscoelastic equivalent), *MAT_RIGID for rigid parts,
// *HOURGLASS per part (IHQ 3 viscous or 5 stiffness, QM, Q1, Q2), *SET_NODE_LIST_TITLE for the
// node sets, *BOUNDARY_SPC_SET, *BOUNDARY_PRESCRIBED_MOTION_SET + *DEFINE_CURVE for uniform
// prescribed velocities, the nodal initial velocities (*INITIAL_VELOCITY on node sets,
// *INITIAL_VELOCITY_GENERATION on parts and rigid parts), contacts, ties, *CONTROL_TERMINATION and
// *CONTROL_TIMESTEP. Returns warnings for what has no keyword in the subset (analytic rigid bodies
// and their contacts, SPH particles, non-uniform prescribed velocities, ...), which is skipped.
// Throws InputError for an unknown unit system (nothing is written then).
std::vector<std::string> write_keyword(const Model& m, const SceneSpec& spec,
                                       const std::string& path, const std::string& units);
// The same deck as text (what write_keyword writes).
std::string keyword_text(const Model& m, const SceneSpec& spec, const std::string& units,
                         std::vector<std::string>* warnings = nullptr);

}  // namespace blunt
