// io/checkpoint.hpp -- HDF5 checkpoints of a whole run, and bitwise restart from them.
//
// A checkpoint holds the state between two cycles (after Solver::step(): x_{n+1}, v_{n+1/2},
// sigma_n, ...), everything the next cycles read:
//   /                      attributes: schema "blunt.checkpoint", schema_version, status ("ok",
//                          or "failed: MESSAGE" for the state a run failed in), time [s],
//                          cycle, scene_file, scene_hash (FNV-1a 64 of the scene text, hex),
//                          counts (num_nodes, num_elements, num_groups, num_particles,
//                          num_rigid_bodies, num_rigid_contacts, num_surface_contacts,
//                          num_ties, num_shell_groups), the caller's string attributes
//                          (blunt_version, git_revision, machine, threads)
//   /scene/text            uint8, the scene file as read (restart compares it byte for byte)
//   /run                   attributes next_history, next_checkpoint [s]: the run driver's
//                          schedule (io/run.hpp)
//   /solver                attributes: time, steps, energy accumulators (SolverState);
//                          contact_nodes int32
//   /nodes                 ext_id int64, dof_mask uint8, x y z x0 y0 z0 vx vy vz fx fy fz mass
//                          inv_mass vpx vpy vpz rx ry rz fcx fcy fcz float64 (one dataset per
//                          component of each NodeStore field, named as the field)
//   /hex/NNNN              one group per element group (attributes part, part_name, num_elem,
//                          num_pad, state_count): ext_id int64 [num_elem], conn_0..7 int32,
//                          sig_xx sig_yy sig_zz sig_xy sig_yz sig_zx, hgs_00..hgs_11, e_int,
//                          e_hg, mass, vol, vol0 [num_pad], mat_state [state_count num_pad]
//                          (the AoSoA layout of HexGroup::mat_state: plastic strain, Prony
//                          internal variables, the alive flag of eroded elements, ...)
//   /shell/NNNN            one group per shell group (attributes part, part_name, num_elem,
//                          num_pad, state_count): ext_id, conn_0..3, state [state_count num_pad]
//                          (ShellGroup::state: stresses per point, plastic strain, alive,
//                          hourglass), e_int, e_hg, mass, area, area0
//   /rotations             the shells' rotational dofs: node int32 (checked), fixed uint8, wx wy
//                          wz mx my mz inertia inv_inertia
//   /particles             ext_id int64, material int32 and the 23 ParticleStore arrays
//                          (x y z vx vy vz fx fy fz mass rho rho0 drho h p sxx syy szz sxy syz
//                          szx e de), in the store's current order; pcx pcy pcz (contact force)
//   /sph                   SphState: rs_xx..rs_zx (artificial stress of the last cycle),
//                          list_x list_y list_z (positions at the last neighbour build),
//                          images, material_velocity; attributes: counters and accumulators
//   /rigid/NNNN            x v force accel rot omega ang_mom torque (attribute name)
//   /contact/rigid/NNNN    ft (friction springs), nodes (slave ids, checked)
//   /contact/surface/NNNN  ft, hit, hit_w, hit_f, hit_pen, the search state (cand_ptr, cand,
//                          active, involved, ref, slave_ref, k_element; attributes margin,
//                          master_mass, searches) and slaves (checked)
//   /ties/NNNN             slaves, weights (checked: the ties are built from the scene)
//   /history               data [rows, columns] float64, attribute columns (names, one a line)
//
// Bitwise restart: the scene is rebuilt from its file (same text), a Solver is constructed on
// it, and read_checkpoint() overwrites every piece of state above. Derived data is either
// saved (contact candidate lists and their reference positions, so the next search happens at
// the same cycle with the same candidates) or rebuilt deterministically from saved inputs (the
// SPH neighbour lists, from the positions of their last build); arrays that every cycle
// rewrites before reading them (corner forces, SPH pair records, chunk results) are not saved.
// tests/checkpoint_test.cpp checks restart == uninterrupted bit for bit.
//
// Compatibility: read_checkpoint() checks the schema and its version, the status, the scene
// text, every count and the external ids of nodes, elements (and their connectivity), particles
// and contact slaves, and throws InputError naming the file and what differs. A missing,
// truncated or corrupt file also gives InputError naming the file (io/h5.hpp). On an error the
// solver and model are left partly overwritten: rebuild them.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "engine/history.hpp"
#include "engine/solver.hpp"

namespace blunt {

inline constexpr std::int64_t kCheckpointSchemaVersion = 2;  // 2: contact entry depths (hit_pen0), shells and rotations

struct CheckpointMeta {
  std::string scene_text;        // the scene file text
  std::string scene_file;        // its name, for messages
  std::string status = "ok";     // "ok", or "failed: ..." (not restartable)
  double next_history = 0.0;     // s, the run driver's next history sample
  double next_checkpoint = 0.0;  // s, its next periodic checkpoint
  std::vector<std::pair<std::string, std::string>> attrs;  // more root attributes (written only)
};

// FNV-1a 64 of text, as 16 hex digits.
std::string scene_hash(const std::string& text);

// Writes the solver's state (its model's stores, SPH, contacts, rigid bodies), the histories
// recorded so far (h may be null) and meta to path, atomically (path.tmp, then renamed).
// Throws std::runtime_error when it cannot write.
void write_checkpoint(const std::string& path, Solver& s, const HistoryRecorder* h,
                      const CheckpointMeta& meta);

// Loads the checkpoint at path into s, a solver constructed on the model built from scene_text
// (stepped or not: everything it carries from cycle to cycle is overwritten), and into h, a
// recorder with the scene's probes (may be null). Returns the stored meta (scene text,
// schedule). Throws InputError (file name first) on any mismatch or unreadable file.
CheckpointMeta read_checkpoint(const std::string& path, Solver& s, HistoryRecorder* h,
                               const std::string& scene_text);

}  // namespace blunt
