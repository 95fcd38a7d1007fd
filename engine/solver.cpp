#include "engine/solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "engine/error.hpp"
#include "engine/rigid.hpp"

namespace blunt {

namespace {
double ramp_factor(const VelocityBC& bc, double t) {
  if (bc.ramp_time <= 0.0) return 1.0;
  return std::clamp(t / bc.ramp_time, 0.0, 1.0);
}

void write_targets(Model& m, const VelocityBC& bc, double amp) {
  NodeStore& n = m.nodes;
  for (std::size_t j = 0; j < bc.nodes.size(); ++j) {
    const auto i = static_cast<std::size_t>(bc.nodes[j]);
    if (bc.dofs & kDofX) n.vpx[i] = amp * bc.vx[j];
    if (bc.dofs & kDofY) n.vpy[i] = amp * bc.vy[j];
    if (bc.dofs & kDofZ) n.vpz[i] = amp * bc.vz[j];
  }
}
}  // namespace

void apply_velocity_bcs(Model& m) {
  NodeStore& n = m.nodes;
  for (const VelocityBC& bc : m.velocity_bcs) {
    for (std::int32_t i : bc.nodes) n.bc[static_cast<std::size_t>(i)] |= bc.dofs;
    write_targets(m, bc, ramp_factor(bc, 0.0));
  }
  for (std::size_t i = 0; i < n.size(); ++i) {
    if (n.bc[i] & kDofX) n.vx[i] = n.vpx[i];
    if (n.bc[i] & kDofY) n.vy[i] = n.vpy[i];
    if (n.bc[i] & kDofZ) n.vz[i] = n.vpz[i];
  }
  // fixed rotations of shell nodes (nodes in no shell have no rotational dofs)
  RotationStore& r = m.rot;
  for (const VelocityBC& bc : m.velocity_bcs)
    for (std::int32_t i : bc.nodes) {
      const int d = bc.rot_dofs != 0 ? r.find(i) : -1;
      if (d < 0) continue;
      const auto k = static_cast<std::size_t>(d);
      r.fixed[k] |= bc.rot_dofs;
      if (bc.rot_dofs & kDofX) r.wx[k] = 0.0;
      if (bc.rot_dofs & kDofY) r.wy[k] = 0.0;
      if (bc.rot_dofs & kDofZ) r.wz[k] = 0.0;
    }
}

Solver::Solver(Model& model, Executor& exec, const SolverOptions& options)
    : model_(model), exec_(exec), opt_(options) {
  pass_hex_ = exec_.pass_id("hex.internal_force");
  pass_node_ = exec_.pass_id("node.assemble+integrate");
  pass_bc_ = exec_.pass_id("bc.velocity");
  pass_energy_ = exec_.pass_id("energy.reduce");
  hex_results_.resize(model_.hex_chunks.size());
  node_results_.resize(model_.num_node_chunks);
  chunk_energy_.resize(4 * model_.hex_chunks.size());
  if (!model_.shell_chunks.empty()) {
    pass_shell_ = exec_.pass_id("shell.internal_force");
    pass_rot_ = exec_.pass_id("shell.rotations");
    shell_results_.resize(model_.shell_chunks.size());
    rot_results_.resize(model_.num_rot_chunks);
    shell_energy_.resize(4 * model_.shell_chunks.size());
  }
  if (model_.particles.size() > 0) {
    sph_ = std::make_unique<SphSystem>(model_.particles, model_.sph_materials, model_.sph_options);
    sph_->initialize(exec_);
    const std::size_t np = model_.particles.size();
    model_.pcx.assign(np, 0.0);
    model_.pcy.assign(np, 0.0);
    model_.pcz.assign(np, 0.0);
  }
  for (const RigidContact& c : model_.contacts) particle_contact_ |= c.particle_slaves;
  for (const SurfaceContact& c : model_.surface_contacts) particle_contact_ |= c.particle_slaves;
  if (!model_.contacts.empty() || !model_.surface_contacts.empty()) {
    pass_contact_ = exec_.pass_id("contact.rigid");
    pass_surface_ = exec_.pass_id("contact.surface");
    pass_contact_serial_ = exec_.pass_id("contact.serial");
    pass_search_ = exec_.pass_id("contact.search");
    contact_chunks_ = make_contact_chunks(model_);
    contact_results_.resize(contact_chunks_.size());
    contact_nodes_ = contact_nodes(model_);
    // A contact spring adds k dt^2 / m = penalty to a node's own k_e dt^2 / m (up to ~2.5-3 at
    // the safety factor): the step shrinks by 1 / sqrt(1 + penalty / 2), which keeps the sum
    // where the element alone was (without it the penalty springs drove the breathing modes of
    // small or soft meshes unstable: tests/contact_test.cpp).
    double pmax = 0.0;
    for (const RigidContact& c : model_.contacts) pmax = std::max(pmax, c.penalty);
    for (const SurfaceContact& c : model_.surface_contacts) pmax = std::max(pmax, c.penalty);
    contact_dt_factor_ = 1.0 / std::sqrt(1.0 + 0.5 * pmax);
    for (SurfaceContact& sc : model_.surface_contacts) {
      surface_contact_search(model_, sc);
      contact_nodes_.insert(contact_nodes_.end(), sc.involved.begin(), sc.involved.end());
    }
    std::sort(contact_nodes_.begin(), contact_nodes_.end());
    contact_nodes_.erase(std::unique(contact_nodes_.begin(), contact_nodes_.end()),
                         contact_nodes_.end());
    for (std::size_t c = 0; c < contact_chunks_.size(); ++c)
      if (c == 0 || contact_chunks_[c].contact != contact_chunks_[c - 1].contact)
        contact_first_.push_back(c);
    contact_first_.push_back(contact_chunks_.size());
    // the bound on the nodes' displacement between searches (SurfaceContact::drift): a rigid
    // part's nodes' largest distance from its centre; the ties' largest sum of |weights| (a chain
    // of ties multiplies them)
    rigid_reach_.assign(model_.rigid_bodies.size(), 0.0);
    for (std::size_t b = 0; b < model_.rigid_bodies.size(); ++b) {
      const std::vector<double>& r0 = model_.rigid_bodies[b].r0;
      for (std::size_t k = 0; k + 2 < r0.size(); k += 3)
        rigid_reach_[b] = std::max(rigid_reach_[b], std::sqrt(r0[k] * r0[k] + r0[k + 1] * r0[k + 1] +
                                                              r0[k + 2] * r0[k + 2]));
    }
    for (const TiedInterface& t : model_.ties) {
      double f = 1.0;
      for (const auto& w : t.weights)
        f = std::max(f, std::abs(w[0]) + std::abs(w[1]) + std::abs(w[2]) + std::abs(w[3]));
      tie_factor_ *= f;
    }
    // the contact forces are zero when a contact pass begins: each cycle's work sums zero them
    // once used (contact_work_after); here for a model that a former solver left otherwise
    clear_contact_forces(model_, contact_nodes_);
  }
}

void Solver::contact_pass() {
  // The penalty stiffness k = penalty m / dt_c^2 takes dt_c once, the stable step of the first
  // cycle: with the current step it would change whenever dt does (a spring that stiffens
  // under a fixed penetration injects energy) and explode on the short last step to t_end.
  // (the step itself when it is fixed or no deformable element limits it: rigid parts only)
  if (dt_contact_ <= 0.0)
    dt_contact_ = opt_.dt_fixed <= 0.0 && std::isfinite(dt_stable_) ? dt_stable_ : dt_next_;
  // the serial parts (clearing, search checks, scatter, work sums) are timed as contact.serial
  auto t0 = std::chrono::steady_clock::now();
  double serial = 0.0;
  auto lap = [&] {
    const auto t1 = std::chrono::steady_clock::now();
    serial += std::chrono::duration<double>(t1 - t0).count();
    t0 = t1;
  };
  // (NodeStore::fc and Model::pc are zero here: contact_work_after and
  // particle_contact_work_after zero them once used)
  double power = 0.0;  // of the contact forces at v_{n-1/2}, summed over the pairs in fixed order
  // one contact after another: two contacts may share a node, a contact's chunks never do
  // (the task bodies capture only `this`: a std::function of one pointer does not allocate)
  for (std::size_t k = 0; k + 1 < contact_first_.size(); ++k) {
    cur_first_ = contact_first_[k];
    exec_.run(pass_contact_, contact_first_[k + 1] - cur_first_, [this](std::size_t c) {
      contact_chunk(model_, contact_chunks_[cur_first_ + c], dt_contact_, dt_prev_,
                    contact_results_[cur_first_ + c]);
    });
  }
  for (RigidBody& body : model_.rigid_bodies) body.force = {0.0, 0.0, 0.0};
  contact_active_ = 0;
  contact_pen_ = 0.0;
  for (std::size_t c = 0; c < contact_chunks_.size(); ++c) {  // why: fixed-order sums
    const ContactChunkResult& r = contact_results_[c];
    RigidBody& body = model_.rigid_bodies[static_cast<std::size_t>(
        model_.contacts[static_cast<std::size_t>(contact_chunks_[c].contact)].body)];
    for (int d = 0; d < 3; ++d) body.force[static_cast<std::size_t>(d)] -= r.force[d];
    contact_active_ += r.active;
    contact_pen_ = std::max(contact_pen_, r.max_penetration);
    power += r.power;
  }
  // node-to-segment contacts: search when needed; then the planes and the narrow phase of all
  // the contacts, each in one parallel pass (a contact writes only its own records; one pass
  // instead of one per contact saves the fork/joins and balances the chunks); serial scatter
  std::vector<SurfaceContact>& scs = model_.surface_contacts;
  for (SurfaceContact& sc : scs)
    surface_contact_update_search(model_, sc, &exec_, pass_search_);  // timed as contact.search
  if (!scs.empty()) {
    t0 = std::chrono::steady_clock::now();
    surface_tasks_.clear();
    for (std::size_t k = 0; k < scs.size(); ++k) {
      surface_contact_planes_prepare(scs[k]);
      const std::size_t n = scs[k].cand_segs.size();
      for (std::size_t b = 0; b < n; b += kPlaneChunk)
        surface_tasks_.push_back({static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(b),
                                  static_cast<std::uint32_t>(std::min(b + kPlaneChunk, n))});
    }
    lap();
    exec_.run(pass_surface_, surface_tasks_.size(), [this](std::size_t t) {
      const SurfaceTask& tk = surface_tasks_[t];
      surface_contact_planes_range(model_, model_.surface_contacts[tk.contact], tk.begin, tk.end);
    });
    t0 = std::chrono::steady_clock::now();
    surface_tasks_.clear();
    for (std::size_t k = 0; k < scs.size(); ++k) {
      const auto na = static_cast<std::uint32_t>(scs[k].active.size());
      for (std::uint32_t b = 0; b < na; b += kSurfaceChunk)
        surface_tasks_.push_back({static_cast<std::uint32_t>(k), b, std::min(b + kSurfaceChunk, na)});
    }
    lap();
    exec_.run(pass_surface_, surface_tasks_.size(), [this](std::size_t t) {
      const SurfaceTask& tk = surface_tasks_[t];
      surface_contact_chunk(model_, model_.surface_contacts[tk.contact], tk.begin, tk.end,
                            dt_contact_, dt_prev_);
    });
    t0 = std::chrono::steady_clock::now();
    for (SurfaceContact& sc : scs)
      contact_active_ += surface_contact_scatter(model_, sc, contact_pen_, power);
    lap();
  }
  t0 = std::chrono::steady_clock::now();
  // the contact forces' work over [t_{n-1/2}, t_n] (v_{n-1/2}): the sum of f . v over the nodes
  // and particles, taken pair by pair (a pair's f on the slave and -N_a f on its segment's
  // nodes, or a rigid contact's f on its slave; the rigid body's share is
  // rigid_bodies_integrate's), which needs no pass over the nodes
  wc_before_ = 0.5 * dt_prev_ * power;
  if (particle_contact_) {  // the particles' contact forces join their SPH forces
    ParticleStore& ps = model_.particles;
    for (std::size_t i = 0; i < ps.size(); ++i) {
      ps.fx[i] += model_.pcx[i];
      ps.fy[i] += model_.pcy[i];
      ps.fz[i] += model_.pcz[i];
    }
  }
  lap();
  exec_.add_time(pass_contact_serial_, serial);
}

double Solver::particle_contact_work_after(double dt) {
  const ParticleStore& ps = model_.particles;
  double w = 0.0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    w += model_.pcx[i] * ps.vx[i] + model_.pcy[i] * ps.vy[i] + model_.pcz[i] * ps.vz[i];
    model_.pcx[i] = model_.pcy[i] = model_.pcz[i] = 0.0;  // used: zero for the next pass
  }
  return 0.5 * dt * w;
}

SphDiagnostics Solver::sph_diagnostics() {
  return sph_ ? sph_->diagnostics(exec_) : SphDiagnostics{};
}

void Solver::rigid_state(std::size_t i, double pos[3], double vel[3]) const {
  const RigidBody& b = model_.rigid_bodies[i];
  const double dt_mid = 0.5 * (dt_prev_ + dt_next_);
  for (std::size_t d = 0; d < 3; ++d) {
    pos[d] = b.x[d] - dt_next_ * b.v[d];
    vel[d] = b.v[d] - 0.5 * dt_mid * b.accel[d];
  }
}

void Solver::element_pass(double dt) {
  exec_.run(pass_hex_, model_.hex_chunks.size(), [&](std::size_t c) {
    hex_force_chunk(model_, model_.hex_chunks[c], dt, hex_results_[c]);
  });
  if (pass_shell_ >= 0)
    exec_.run(pass_shell_, model_.shell_chunks.size(), [&](std::size_t c) {
      shell_force_chunk(model_, model_.shell_chunks[c], dt, shell_results_[c]);
    });
}

namespace {
// The smallest time step of each group from the chunks' results.
template <class Chunks, class Results>
std::vector<double> group_minima(std::size_t groups, const Chunks& chunks, const Results& results) {
  std::vector<double> dt(groups, std::numeric_limits<double>::infinity());
  for (std::size_t c = 0; c < results.size(); ++c) {
    const auto g = static_cast<std::size_t>(chunks[c].group);
    dt[g] = std::min(dt[g], results[c].dt_min);
  }
  return dt;
}
}  // namespace

std::vector<double> Solver::element_time_steps() {
  element_pass(0.0);
  return group_minima(model_.groups.size(), model_.hex_chunks, hex_results_);
}

std::vector<double> Solver::shell_time_steps() {
  element_pass(0.0);
  return group_minima(model_.shells.size(), model_.shell_chunks, shell_results_);
}

void Solver::apply_velocity_targets(double t) {
  const auto t0 = std::chrono::steady_clock::now();
  for (const VelocityBC& bc : model_.velocity_bcs)
    if (bc.ramp_time > 0.0) write_targets(model_, bc, ramp_factor(bc, t));
  exec_.add_time(pass_bc_,
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
}

void Solver::element_failure(const std::string& who, double size, const char* degenerate,
                             const char* unit) const {
  std::ostringstream s;
  s << who;
  if (!(size > 0.0))
    s << " " << degenerate << size << unit;
  else
    s << " has a non-finite or non-positive time step (NaN in its nodes or state)";
  s << " at cycle " << cycle_ << ", time " << t_ << " s";
  throw SolverFailure(s.str(), cycle_, t_);
}

void Solver::step() {
  if (started_) {
    t_ = last_step_ ? opt_.t_end : t_ + dt_next_;
    dt_prev_ = dt_next_;
    ++cycle_;
  }
  started_ = true;

  // 1-2. element forces at t_n and failure check
  element_pass(dt_prev_);
  double dt_min = std::numeric_limits<double>::infinity();
  int dt_chunk = -1;
  for (std::size_t c = 0; c < hex_results_.size(); ++c) {
    const HexChunkResult& r = hex_results_[c];
    if (r.bad >= 0) {
      const HexChunk& ch = model_.hex_chunks[c];
      element_failure(model_.describe_element(ch.group, static_cast<std::size_t>(r.bad)),
                      r.bad_volume, "is inverted or degenerate (volume ", " m^3)");
    }
    if (r.dt_min < dt_min) {
      dt_min = r.dt_min;
      dt_chunk = static_cast<int>(c);
    }
  }
  int shell_part = -1;  // the shell part that limits the step, if a shell does
  for (std::size_t c = 0; c < shell_results_.size(); ++c) {
    const ShellChunkResult& r = shell_results_[c];
    const ShellChunk& ch = model_.shell_chunks[c];
    if (r.bad >= 0)
      element_failure(model_.describe_shell(ch.group, static_cast<std::size_t>(r.bad)),
                      r.bad_area, "is degenerate (area ", " m^2)");
    if (r.dt_min < dt_min) {
      dt_min = r.dt_min;
      shell_part = model_.shells[static_cast<std::size_t>(ch.group)].part;
    }
  }
  // 2b. SPH particles: forces at t_n and their time step (with its own Courant factor)
  double dt_sph = std::numeric_limits<double>::infinity();
  if (sph_) {
    sph_->compute_forces(exec_, dt_prev_, cycle_, t_);
    dt_sph = sph_->stable_dt();
  }
  dt_stable_ = std::min(opt_.dt_safety * dt_min, dt_sph) * contact_dt_factor_;
  if (dt_sph < opt_.dt_safety * dt_min) dt_chunk = -2;  // the particles limit it
  dt_part_ = dt_chunk == -2  ? -2
             : dt_chunk >= 0 ? model_
                                   .groups[static_cast<std::size_t>(
                                       model_.hex_chunks[static_cast<std::size_t>(dt_chunk)].group)]
                                   .part
                             : -1;
  if (shell_part >= 0 && dt_chunk != -2) dt_part_ = shell_part;
  // 3. next step
  double dt = opt_.dt_fixed > 0.0 ? opt_.dt_fixed : dt_stable_;
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    std::ostringstream s;
    s << "time step " << dt << " s is not positive and finite at cycle " << cycle_ << ", time "
      << t_ << " s";
    throw SolverFailure(s.str(), cycle_, t_);
  }
  last_step_ = opt_.t_end > 0.0 && t_ < opt_.t_end && dt >= opt_.t_end - t_;
  if (last_step_) dt = opt_.t_end - t_;
  dt_next_ = dt;

  // 4. contact forces at t_n (the penalty stiffness uses dt_next)
  if (pass_contact_ >= 0) contact_pass();

  // 5-7. nodes
  apply_velocity_targets(t_ + 0.5 * dt_next_);
  // why one task for both: a chunk's forces are still in cache when it is integrated, and the
  // cycle has one synchronisation less
  if (model_.ties.empty()) {
    exec_.run(pass_node_, model_.num_node_chunks, [&](std::size_t c) {
      node_assemble_chunk(model_, c);
      node_integrate_chunk(model_, c, dt_prev_, dt_next_, node_results_[c]);
    });
  } else {  // tied slaves hand their forces to their masters between assembly and integration
    exec_.run(pass_node_, model_.num_node_chunks,
              [&](std::size_t c) { node_assemble_chunk(model_, c); });
    tie_scatter_forces(model_);
    exec_.run(pass_node_, model_.num_node_chunks, [&](std::size_t c) {
      node_integrate_chunk(model_, c, dt_prev_, dt_next_, node_results_[c]);
    });
  }
  if (pass_rot_ >= 0)  // the shells' rotational dofs
    exec_.run(pass_rot_, model_.num_rot_chunks, [&](std::size_t c) {
      rot_integrate_chunk(model_, c, dt_prev_, dt_next_, rot_results_[c]);
    });
  if (sph_) sph_->integrate(exec_, dt_prev_, dt_next_);
  double ke = 0.0, wb = 0.0, wa = 0.0, s2 = 0.0;
  for (const NodeChunkResult& r : node_results_) {  // why: fixed-order sum
    ke += r.kinetic;
    wb += r.w_before;
    wa += r.w_after;
    s2 = std::max(s2, r.speed2);
  }
  for (const RotChunkResult& r : rot_results_) ke += r.kinetic;
  double wcb = wc_before_, wca = 0.0;
  if (!model_.rigid_bodies.empty())  // before the ties: a rigid part may hold tie masters
    rigid_bodies_integrate(model_, dt_prev_, dt_next_, ke, wcb, wca);
  if (!model_.ties.empty()) tie_gather(model_, true);
  if (!model_.surface_contacts.empty()) {
    // no node moved more than dt v_max in this step: the nodes' own speeds, a rigid part's
    // |v| + |w| r_max, a tied slave's masters' weighted (SurfaceContact::drift)
    double vmax = std::sqrt(s2);
    for (std::size_t b = 0; b < model_.rigid_bodies.size(); ++b) {
      const RigidBody& rb = model_.rigid_bodies[b];
      if (rb.nodes.empty()) continue;
      const double v = std::sqrt(rb.v[0] * rb.v[0] + rb.v[1] * rb.v[1] + rb.v[2] * rb.v[2]);
      const double w = std::sqrt(rb.omega[0] * rb.omega[0] + rb.omega[1] * rb.omega[1] +
                                 rb.omega[2] * rb.omega[2]);
      vmax = std::max(vmax, v + w * rigid_reach_[b]);
    }
    const double d = dt_next_ * vmax * tie_factor_;
    for (SurfaceContact& sc : model_.surface_contacts) sc.drift += d;
  }
  if (pass_contact_ >= 0) {  // timed as contact.serial (the particles' part is serial)
    wca += contact_work_after(model_, contact_nodes_, dt_next_, &exec_, pass_contact_serial_);
    if (particle_contact_) {
      const auto t0 = std::chrono::steady_clock::now();
      wca += particle_contact_work_after(dt_next_);
      exec_.add_time(pass_contact_serial_,
                     std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
  }
  wc_n_ = wc_acc_ + wcb;
  wc_acc_ += wcb + wca;
  if (!std::isfinite(ke)) {
    std::ostringstream s;
    s << "kinetic energy is not finite at cycle " << cycle_ << ", time " << t_ << " s";
    throw SolverFailure(s.str(), cycle_, t_);
  }
  kinetic_n_ = ke;
  w_n_ = w_acc_ + wb;
  w_acc_ += wb + wa;
  if (!have_e0_) energy();  // why: the balance is measured against the state at t_0
}

bool Solver::finished() const {
  if (opt_.max_cycles > 0 && cycle_ + 1 >= opt_.max_cycles) return true;
  return started_ && t_ >= opt_.t_end;
}

namespace {
// The energy partial sums of the elements [b, e) of a group, in a fixed order: internal,
// hourglass, and the eroded elements' (frozen) internal energy and count (dead(i): eroded;
// looked at only when the material erodes).
template <class Dead>
void energy_partials(std::size_t b, std::size_t e, const AlignedVector<double>& e_int,
                     const AlignedVector<double>& e_hg, bool erodes, const Dead& dead,
                     double* out) {
  double ei = 0.0, eh = 0.0, ee = 0.0, ne = 0.0;
  for (std::size_t i = b; i < e; ++i) {
    ei += e_int[i];
    eh += e_hg[i];
  }
  if (erodes) {
    for (std::size_t i = b; i < e; ++i)
      if (dead(i)) {
        ee += e_int[i];
        ne += 1.0;
      }
  }
  out[0] = ei;
  out[1] = eh;
  out[2] = ee;
  out[3] = ne;
}
}  // namespace

std::vector<PartEnergy> part_energies(const Model& m) {
  std::vector<PartEnergy> out(m.registry.parts.size());
  std::vector<bool> used(out.size(), false);
  auto add = [&](int part, std::size_t n, const AlignedVector<double>& e_int,
                 const AlignedVector<double>& e_hg) {
    if (part < 0) return;
    const auto k = static_cast<std::size_t>(part);
    used[k] = true;
    out[k].elements += n;
    for (std::size_t i = 0; i < n; ++i) {
      out[k].internal += e_int[i];
      out[k].hourglass += e_hg[i];
    }
  };
  for (const HexGroup& g : m.groups)
    if (!g.rigid) add(g.part, g.num_elem, g.e_int, g.e_hg);
  for (const ShellGroup& g : m.shells) add(g.part, g.num_elem, g.e_int, g.e_hg);
  std::vector<PartEnergy> parts;
  for (std::size_t k = 0; k < out.size(); ++k)
    if (used[k]) {
      out[k].name = m.registry.parts[k].name;
      parts.push_back(out[k]);
    }
  return parts;
}

EnergyBalance Solver::energy() {
  exec_.run(pass_energy_, model_.hex_chunks.size(), [&](std::size_t c) {
    const HexChunk& ch = model_.hex_chunks[c];
    const HexGroup& g = model_.groups[static_cast<std::size_t>(ch.group)];
    energy_partials(
        ch.begin, ch.end, g.e_int, g.e_hg, g.alive_state >= 0,
        [&](std::size_t i) { return g.state(g.alive_state, i) == 0.0; }, &chunk_energy_[4 * c]);
  });
  if (pass_shell_ >= 0)
    exec_.run(pass_energy_, model_.shell_chunks.size(), [&](std::size_t c) {
      const ShellChunk& ch = model_.shell_chunks[c];
      const ShellGroup& g = model_.shells[static_cast<std::size_t>(ch.group)];
      energy_partials(
          ch.begin, ch.end, g.e_int, g.e_hg, g.control.layout.alive >= 0,
          [&](std::size_t i) { return !g.alive(i); }, &shell_energy_[4 * c]);
    });
  EnergyBalance b;
  double ne = 0.0;
  auto add = [&](const std::vector<double>& partials) {  // why: fixed-order sums
    for (std::size_t c = 0; c < partials.size() / 4; ++c) {
      b.internal += partials[4 * c];
      b.hourglass += partials[4 * c + 1];
      b.eroded += partials[4 * c + 2];
      ne += partials[4 * c + 3];
    }
  };
  add(chunk_energy_);  // the hexahedra, then the shells
  add(shell_energy_);
  b.num_eroded = static_cast<std::int64_t>(ne);
  b.kinetic = kinetic_n_;
  b.external_work = w_n_;
  if (sph_) {
    const SphDiagnostics d = sph_->diagnostics(exec_);
    b.sph_kinetic = d.kinetic;
    b.sph_internal = d.internal;
    b.kinetic += d.kinetic;
    b.internal += d.internal;
    b.external_work += d.boundary_work;
  }
  b.contact = -wc_n_;
  b.total = b.kinetic + b.internal + b.hourglass + b.contact;
  if (!have_e0_) {
    e0_ = b.total - b.external_work;
    have_e0_ = true;
  }
  b.error = b.total - e0_ - b.external_work;
  const double scale = std::max({std::abs(e0_), std::abs(b.external_work), std::abs(b.total),
                                 std::numeric_limits<double>::min()});
  b.relative_error = b.error / scale;
  return b;
}

void Solver::node_state(std::size_t i, double pos[3], double vel[3]) const {
  const NodeStore& n = model_.nodes;
  const double dt_mid = 0.5 * (dt_prev_ + dt_next_);
  const double v[3] = {n.vx[i], n.vy[i], n.vz[i]};
  const double x[3] = {n.x[i], n.y[i], n.z[i]};
  const double f[3] = {n.fx[i] + n.rx[i], n.fy[i] + n.ry[i], n.fz[i] + n.rz[i]};
  for (int d = 0; d < 3; ++d) {
    pos[d] = x[d] - dt_next_ * v[d];
    vel[d] = v[d] - 0.5 * dt_mid * f[d] * n.inv_mass[i];
  }
}

}  // namespace blunt

namespace blunt {

SolverState Solver::save_state() const {
  SolverState s;
  s.t = t_;
  s.dt_prev = dt_prev_;
  s.dt_next = dt_next_;
  s.dt_stable = dt_stable_;
  s.dt_part = dt_part_;
  s.cycle = cycle_;
  s.started = started_;
  s.last_step = last_step_;
  s.w_acc = w_acc_;
  s.w_n = w_n_;
  s.kinetic_n = kinetic_n_;
  s.have_e0 = have_e0_;
  s.e0 = e0_;
  s.wc_acc = wc_acc_;
  s.wc_n = wc_n_;
  s.wc_before = wc_before_;
  s.dt_contact = dt_contact_;
  s.contact_dt_factor = contact_dt_factor_;
  s.contact_active = contact_active_;
  s.contact_pen = contact_pen_;
  s.contact_nodes = contact_nodes_;
  return s;
}

void Solver::restore_state(const SolverState& s) {
  const auto nn = static_cast<std::int32_t>(model_.num_nodes());
  for (std::int32_t j : s.contact_nodes)
    if (j < 0 || j >= nn)
      throw std::invalid_argument("solver state: contact node " + std::to_string(j) +
                                  " is not a node of the model");
  t_ = s.t;
  dt_prev_ = s.dt_prev;
  dt_next_ = s.dt_next;
  dt_stable_ = s.dt_stable;
  dt_part_ = s.dt_part;
  cycle_ = s.cycle;
  started_ = s.started;
  last_step_ = s.last_step;
  w_acc_ = s.w_acc;
  w_n_ = s.w_n;
  kinetic_n_ = s.kinetic_n;
  have_e0_ = s.have_e0;
  e0_ = s.e0;
  wc_acc_ = s.wc_acc;
  wc_n_ = s.wc_n;
  wc_before_ = s.wc_before;
  dt_contact_ = s.dt_contact;
  contact_dt_factor_ = s.contact_dt_factor;
  contact_active_ = s.contact_active;
  contact_pen_ = s.contact_pen;
  // (the constructor derived the same list from the same model; the saved one is authoritative)
  if (pass_contact_ >= 0) contact_nodes_ = s.contact_nodes;
}

}  // namespace blunt
