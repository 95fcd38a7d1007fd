// Checkpoints and restart (io/checkpoint.hpp, io/run.hpp, `blunt run --restart`): a run
// checkpointed at cycle N and restarted in a fresh model continues bit for bit as the run that
// was never stopped (positions, velocities, stresses, material state, energies, histories), for
// plasticity with erosion, visco-hyperelasticity with a tie, node-to-segment contact with
// friction and a rotating rigid part, SPH with artificial stress and particle contact, shells
// with rotational dofs and erosion on a brick core, at 1 and
// 2 threads; bad checkpoints (garbage, truncated, missing, another scene, another model, a
// failed run's state) are refused with the file named; the CLI resumes a stopped or interrupted
// run to the uninterrupted run's histories.csv.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "engine/error.hpp"
#include "io/checkpoint.hpp"
#include "io/h5.hpp"
#include "io/run.hpp"
#include "io/scene_reader.hpp"
#include "test_util.hpp"

namespace {

namespace fs = std::filesystem;
using namespace blunt;
using blunt::test::read_file;
using blunt::test::same_bits;
using blunt::test::with;

// (a) a Johnson-Cook block (rate and thermal terms, erosion) thrown at a rigid wall
const std::string kPlasticScene = R"([scene]
title = "JC block on a wall"

[run]
end_time = "1 ms"

[output]
history_interval = "0.1 us"

[materials.steel]
model = "johnson_cook"
density = "7850 kg/m^3"
young_modulus = "200 GPa"
poisson_ratio = 0.3
yield_stress = "350 MPa"
hardening_modulus = "275 MPa"
hardening_exponent = 0.36
strain_rate_coefficient = 0.022
thermal_softening_exponent = 1.0
room_temperature = "293 K"
melt_temperature = "1800 K"
specific_heat = "477 J/kg/K"
failure_strain = 0.03

[parts.block]
material = "steel"
block = { origin = ["0 mm", "0 mm", "0.01 mm"], size = ["6 mm", "6 mm", "10 mm"], divisions = [3, 3, 5] }

[rigid.wall]
shape = "plane"
centre = [0, 0, 0]
normal = [0, 0, 1]
fixed = true

[[contact]]
master = "wall"
slave_parts = "block"

[[initial_velocity]]
part = "block"
velocity = ["30 m/s", "-20 m/s", "-400 m/s"]

[node_sets.top]
part = "block"
face = "z+"

[element_sets.all]
part = "block"

[[history]]
quantity = "velocity"
node_set = "top"
components = "xyz"

[[history]]
quantity = "stress"
element_set = "all"
components = "xx zz xy"
)";

// (b) a visco-Ogden gel tied to an Ogden skin block, squeezed from the top
const std::string kViscoScene = R"([scene]
title = "visco-Ogden on Ogden, tied"

[run]
end_time = "10 ms"

[output]
history_interval = "1 us"

[materials.gel]
library = "sebs_organ_gel"

[materials.skin]
library = "vinyl_skin"

[parts.skin]
material = "skin"
block = { origin = ["0 mm", "0 mm", "-4 mm"], size = ["12 mm", "12 mm", "4 mm"], divisions = [3, 3, 1] }

[parts.gel]
material = "gel"
block = { origin = ["0 mm", "0 mm", "0 mm"], size = ["12 mm", "12 mm", "8 mm"], divisions = [4, 4, 3] }

[[tie]]
master_parts = "skin"
slave_parts = "gel"

[node_sets.base]
part = "skin"
face = "z-"

[node_sets.top]
part = "gel"
face = "z+"

[[boundary]]
node_set = "base"
type = "fixed"

[[boundary]]
node_set = "top"
type = "velocity"
dofs = "xz"
velocity = ["1 m/s", 0, "-3 m/s"]
ramp_time = "20 us"

[[initial_velocity]]
part = "gel"
velocity = [0, "0.5 m/s", 0]
gradient = [[0, 0, 0], [0, 0, 0], [0, 0, "-300 1/s"]]

[element_sets.gel]
part = "gel"

[[history]]
quantity = "reaction"
node_set = "base"
components = "xyz"

[[history]]
quantity = "stress"
element_set = "gel"
components = "zz xy"
)";

// (c) a rotating rigid part and a sliding block on a gel base: node-to-segment contact with
// friction both against the rigid part's faces and between deformable parts
const std::string kContactScene = R"([scene]
title = "friction contact with a rigid part"

[run]
end_time = "5 ms"

[output]
history_interval = "1 us"

[materials.gel]
library = "sebs_muscle"

[materials.steel]
model = "elastic"
density = "7850 kg/m^3"
young_modulus = "210 GPa"
poisson_ratio = 0.3

[parts.base]
material = "gel"
block = { origin = ["-20 mm", "-10 mm", "-8 mm"], size = ["40 mm", "20 mm", "8 mm"], divisions = [10, 5, 2] }

[parts.striker]
material = "steel"
block = { origin = ["-16 mm", "-4 mm", "0.05 mm"], size = ["8 mm", "8 mm", "4 mm"], divisions = [2, 2, 1] }

[parts.slider]
material = "gel"
block = { origin = ["4 mm", "-4 mm", "0.05 mm"], size = ["8 mm", "8 mm", "4 mm"], divisions = [3, 3, 2] }

[rigid.striker]
part = "striker"
velocity = ["2 m/s", 0, "-6 m/s"]
angular_velocity = ["40 1/s", "-60 1/s", "100 1/s"]

[[contact]]
master = "striker"
slave_parts = "base"
friction = 0.3

[[contact]]
master_parts = "base"
slave_parts = "slider"
friction = 0.4
damping = 0.1

[[initial_velocity]]
part = "slider"
velocity = ["-4 m/s", "1 m/s", "-5 m/s"]

[node_sets.bottom]
part = "base"
face = "z-"

[[boundary]]
node_set = "bottom"
type = "fixed"

[node_sets.slider]
part = "slider"
all = true

[[history]]
quantity = "velocity"
node_set = "slider"
components = "xyz"
)";

// (d) an SPH gel block (artificial stress, order-1 correction) on a hex plate
const std::string kSphScene = R"([scene]
title = "SPH block on a plate"

[run]
end_time = "8 ms"

[output]
history_interval = "1 us"

[materials.mediastinum]
library = "sebs_mediastinum"

[materials.muscle]
library = "sebs_muscle"

[parts.plate]
material = "muscle"
block = { origin = ["-12 mm", "-12 mm", "-4 mm"], size = ["24 mm", "24 mm", "4 mm"], divisions = [6, 6, 2] }

[particles.gel]
material = "mediastinum"
spacing = "2 mm"
box = { min = ["-6 mm", "-6 mm", "0.2 mm"], max = ["6 mm", "6 mm", "10.2 mm"] }
velocity = ["1 m/s", 0, "-6 m/s"]

[[contact]]
master_parts = "plate"
slave_particles = "gel"
friction = 0.2

[node_sets.plate]
part = "plate"
all = true

[[history]]
quantity = "velocity"
node_set = "plate"
components = "z"
)";

// A model, its solver and histories sampled after every cycle.
struct Sim {
  BuiltScene scene;
  std::unique_ptr<Executor> exec;
  std::unique_ptr<Solver> solver;
  HistoryRecorder hist;
  Sim(const std::string& text, int threads) {
    scene = build_scene(read_scene_string(text, "scene.toml"));
    exec = std::make_unique<Executor>(threads);
    solver = std::make_unique<Solver>(scene.model, *exec, scene.options);
    for (const HistoryProbe& p : scene.probes) hist.add_probe(p);
  }
  void steps(int n) {
    for (int i = 0; i < n; ++i) {
      solver->step();
      hist.sample(*solver);
    }
  }
  Model& model() { return scene.model; }
};

bool same_doubles(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}
template <std::size_t N>
bool same_doubles(const std::array<double, N>& a, const std::array<double, N>& b) {
  return std::memcmp(a.data(), b.data(), N * sizeof(double)) == 0;
}
bool same_bits_d(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

// Everything the two runs computed, bit for bit.
void expect_identical(Sim& a, Sim& b) {
  Model& ma = a.model();
  Model& mb = b.model();
  EXPECT_EQ(a.solver->cycle(), b.solver->cycle());
  EXPECT_TRUE(same_bits_d(a.solver->time(), b.solver->time()));
  EXPECT_TRUE(same_bits_d(a.solver->dt(), b.solver->dt()));
  const NodeStore& na = ma.nodes;
  const NodeStore& nb = mb.nodes;
  EXPECT_TRUE(same_bits(na.x, nb.x) && same_bits(na.y, nb.y) && same_bits(na.z, nb.z))
      << "positions";
  EXPECT_TRUE(same_bits(na.vx, nb.vx) && same_bits(na.vy, nb.vy) && same_bits(na.vz, nb.vz))
      << "velocities";
  EXPECT_TRUE(same_bits(na.fx, nb.fx) && same_bits(na.rx, nb.rx) && same_bits(na.fcz, nb.fcz))
      << "forces";
  ASSERT_EQ(ma.groups.size(), mb.groups.size());
  for (std::size_t g = 0; g < ma.groups.size(); ++g) {
    const HexGroup& ga = ma.groups[g];
    const HexGroup& gb = mb.groups[g];
    for (std::size_t k = 0; k < 6; ++k) EXPECT_TRUE(same_bits(ga.sig[k], gb.sig[k])) << "stress";
    for (std::size_t k = 0; k < 12; ++k) EXPECT_TRUE(same_bits(ga.hgs[k], gb.hgs[k])) << "hgs";
    EXPECT_TRUE(same_bits(ga.e_int, gb.e_int) && same_bits(ga.e_hg, gb.e_hg)) << "energies";
    EXPECT_TRUE(same_bits(ga.vol, gb.vol)) << "volumes";
    EXPECT_TRUE(same_bits(ga.mat_state, gb.mat_state)) << "material state";
  }
  ASSERT_EQ(ma.shells.size(), mb.shells.size());
  for (std::size_t g = 0; g < ma.shells.size(); ++g) {
    const ShellGroup& ga = ma.shells[g];
    const ShellGroup& gb = mb.shells[g];
    EXPECT_TRUE(same_bits(ga.state, gb.state)) << "shell state";
    EXPECT_TRUE(same_bits(ga.e_int, gb.e_int) && same_bits(ga.e_hg, gb.e_hg)) << "shell energies";
    EXPECT_TRUE(same_bits(ga.area, gb.area)) << "shell areas";
  }
  EXPECT_TRUE(same_bits(ma.rot.wx, mb.rot.wx) && same_bits(ma.rot.wy, mb.rot.wy) &&
              same_bits(ma.rot.wz, mb.rot.wz) && same_bits(ma.rot.mx, mb.rot.mx))
      << "rotational dofs";
  const ParticleStore& pa = ma.particles;
  const ParticleStore& pb = mb.particles;
  EXPECT_TRUE(same_bits(pa.x, pb.x) && same_bits(pa.vz, pb.vz) && same_bits(pa.rho, pb.rho) &&
              same_bits(pa.sxy, pb.sxy) && same_bits(pa.e, pb.e) && same_bits(pa.fx, pb.fx))
      << "particles";
  ASSERT_EQ(ma.rigid_bodies.size(), mb.rigid_bodies.size());
  for (std::size_t r = 0; r < ma.rigid_bodies.size(); ++r) {
    const RigidBody& ra = ma.rigid_bodies[r];
    const RigidBody& rb = mb.rigid_bodies[r];
    EXPECT_TRUE(same_doubles(ra.x, rb.x) && same_doubles(ra.v, rb.v) &&
                same_doubles(ra.rot, rb.rot) && same_doubles(ra.omega, rb.omega) &&
                same_doubles(ra.force, rb.force))
        << "rigid body " << ra.name;
  }
  // the derived search data too: the same searches at the same cycles, the same lists
  for (std::size_t c = 0; c < ma.surface_contacts.size(); ++c) {
    const SurfaceContact& ca = ma.surface_contacts[c];
    const SurfaceContact& cb = mb.surface_contacts[c];
    EXPECT_EQ(ca.hit, cb.hit);
    EXPECT_TRUE(same_doubles(ca.ft, cb.ft));
    EXPECT_EQ(ca.searches, cb.searches) << ca.name;
    EXPECT_EQ(ca.cand, cb.cand) << ca.name;
    EXPECT_EQ(ca.active, cb.active) << ca.name;
    EXPECT_TRUE(same_doubles(ca.ref, cb.ref)) << ca.name;
  }
  if (a.solver->sph()) {
    ASSERT_NE(b.solver->sph(), nullptr);
    EXPECT_EQ(a.solver->sph()->neighbours().ptr(), b.solver->sph()->neighbours().ptr());
    EXPECT_TRUE(a.solver->sph()->neighbours().idx() == b.solver->sph()->neighbours().idx());
  }
  const EnergyBalance ea = a.solver->energy();
  const EnergyBalance eb = b.solver->energy();
  EXPECT_TRUE(same_bits_d(ea.total, eb.total) && same_bits_d(ea.error, eb.error) &&
              same_bits_d(ea.contact, eb.contact) &&
              same_bits_d(ea.external_work, eb.external_work) &&
              same_bits_d(ea.internal, eb.internal) && same_bits_d(ea.kinetic, eb.kinetic))
      << "energy balance " << ea.total << " vs " << eb.total;
  ASSERT_EQ(a.hist.num_rows(), b.hist.num_rows());
  EXPECT_TRUE(same_doubles(a.hist.data(), b.hist.data())) << "histories";
}

class CheckpointTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::random_device rd;
    const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
    dir_ = fs::temp_directory_path() /
           ("blunt_ckpt_" + std::to_string(stamp) + "_" + std::to_string(rd()));
    ASSERT_TRUE(fs::create_directories(dir_));
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  std::string checkpoint(Sim& s, const std::string& text, const std::string& name) const {
    const std::string path = (dir_ / name).string();
    CheckpointMeta meta;
    meta.scene_text = text;
    meta.scene_file = "scene.toml";
    write_checkpoint(path, *s.solver, &s.hist, meta);
    return path;
  }

  // Uninterrupted n + m cycles (1 thread) against n cycles (t1 threads), checkpoint, restart in
  // a fresh model (t2 threads), m cycles. Returns the reference run and what happened in its
  // last m cycles (so that a test can check that they exercised what it is about).
  struct Window {
    std::int64_t eroded_n = 0, eroded_end = 0;
    std::int32_t max_active = 0;
    std::vector<std::int64_t> searches_n, searches_end;
    std::int64_t sph_builds_n = 0, sph_builds_end = 0;
    std::size_t max_friction = 0;  // most slaves with a friction force, any cycle
  };
  std::unique_ptr<Sim> restart_matches(const std::string& text, int n, int m, int t1, int t2,
                                       Window& w) {
    auto ref = std::make_unique<Sim>(text, 1);
    ref->steps(n);
    auto snapshot = [&](std::int64_t& eroded, std::vector<std::int64_t>& searches,
                        std::int64_t& builds) {
      eroded = ref->solver->energy().num_eroded;
      searches.clear();
      for (const SurfaceContact& c : ref->model().surface_contacts) searches.push_back(c.searches);
      builds = ref->solver->sph() ? ref->solver->sph()->neighbours().builds() : 0;
    };
    snapshot(w.eroded_n, w.searches_n, w.sph_builds_n);
    for (int k = 0; k < m; ++k) {
      ref->steps(1);
      w.max_active = std::max(w.max_active, ref->solver->contact_active());
      std::size_t nf = 0;
      for (const SurfaceContact& c : ref->model().surface_contacts)
        for (std::size_t i = 0; i < c.ft.size(); i += 3)
          nf += c.ft[i] != 0.0 || c.ft[i + 1] != 0.0 || c.ft[i + 2] != 0.0;
      w.max_friction = std::max(w.max_friction, nf);
    }
    snapshot(w.eroded_end, w.searches_end, w.sph_builds_end);
    Sim first(text, t1);
    first.steps(n);
    const std::string path = checkpoint(first, text, "ck.h5");
    EXPECT_FALSE(fs::exists(path + ".tmp"));
    Sim second(text, t2);
    read_checkpoint(path, *second.solver, &second.hist, text);
    EXPECT_EQ(second.solver->cycle(), n - 1);
    EXPECT_EQ(second.hist.num_rows(), static_cast<std::size_t>(n));
    second.steps(m);
    expect_identical(*ref, second);
    return ref;
  }

  fs::path dir_;
};

TEST_F(CheckpointTest, PlasticityWithErosionRestartsBitwise) {
  for (auto [t1, t2] : {std::pair{1, 2}, std::pair{2, 1}}) {
    SCOPED_TRACE("threads " + std::to_string(t1) + " then " + std::to_string(t2));
    Window w;
    restart_matches(kPlasticScene, 40, 80, t1, t2, w);
    // the continuation went through plastic flow and erosion, in contact with the wall
    EXPECT_GT(w.eroded_n, 0);
    EXPECT_GT(w.eroded_end, w.eroded_n);
    EXPECT_GT(w.max_active, 0);
  }
}

TEST_F(CheckpointTest, ViscoOgdenWithTieRestartsBitwise) {
  for (auto [t1, t2] : {std::pair{1, 2}, std::pair{2, 1}}) {
    SCOPED_TRACE("threads " + std::to_string(t1) + " then " + std::to_string(t2));
    Window w;
    auto ref = restart_matches(kViscoScene, 50, 50, t1, t2, w);
    ASSERT_EQ(ref->model().ties.size(), 1u);
    EXPECT_GT(ref->model().ties[0].slaves.size(), 10u);
    EXPECT_TRUE(std::holds_alternative<ViscoOgdenParams>(ref->model().groups[1].material));
  }
}

TEST_F(CheckpointTest, FrictionContactWithRigidPartRestartsBitwise) {
  for (auto [t1, t2] : {std::pair{1, 2}, std::pair{2, 1}}) {
    SCOPED_TRACE("threads " + std::to_string(t1) + " then " + std::to_string(t2));
    Window w;
    auto ref = restart_matches(kContactScene, 30, 40, t1, t2, w);
    // searches after the checkpoint (the restart reproduces the search schedule, not only the
    // state), friction springs and contact in the continuation, a rotating rigid part
    bool searched = false;
    for (std::size_t c = 0; c < w.searches_n.size(); ++c)
      searched |= w.searches_end[c] > w.searches_n[c];
    EXPECT_TRUE(searched);
    EXPECT_GT(w.max_friction, 10u);
    EXPECT_GT(w.max_active, 10);
    ASSERT_EQ(ref->model().rigid_bodies.size(), 1u);
    EXPECT_TRUE(ref->model().rigid_bodies[0].rotates);
    EXPECT_NE(ref->model().rigid_bodies[0].rot[1], 0.0);
  }
}

TEST_F(CheckpointTest, SphWithArtificialStressAndContactRestartsBitwise) {
  for (auto [t1, t2] : {std::pair{1, 2}, std::pair{2, 1}}) {
    SCOPED_TRACE("threads " + std::to_string(t1) + " then " + std::to_string(t2));
    Window w;
    auto ref = restart_matches(kSphScene, 60, 60, t1, t2, w);
    ASSERT_NE(ref->solver->sph(), nullptr);
    EXPECT_TRUE(ref->solver->sph()->options().artificial_stress);
    EXPECT_GT(w.sph_builds_end, w.sph_builds_n) << "no neighbour rebuild after the checkpoint";
    EXPECT_GT(w.max_active, 5);
    EXPECT_GT(w.max_friction, 5u);
  }
}

// The same with the particles' forces extrapolated between evaluations (SphOptions::subcycles =
// 3) and the plate in resin (its step is some 30 times below the particles', so every interval
// is 3 cycles): the checkpoint falls inside an interval (after cycle 199), so the last two
// evaluations' forces and the times since them come back with it.
TEST_F(CheckpointTest, SubcycledSphRestartsBitwiseInsideAnInterval) {
  const std::string text =
      with(kSphScene, "library = \"sebs_muscle\"", "library = \"resin_bone\"") +
      "\n[sph]\nsubcycles = 3\n";
  {
    Sim probe(text, 1);
    probe.steps(200);
    ASSERT_NE(probe.solver->sph(), nullptr);
    EXPECT_GT(probe.solver->sph()->save_state().sub_count, 0) << "cycle 199 ends an interval";
  }
  for (auto [t1, t2] : {std::pair{1, 2}, std::pair{2, 1}}) {
    SCOPED_TRACE("threads " + std::to_string(t1) + " then " + std::to_string(t2));
    Window w;
    auto ref = restart_matches(text, 200, 100, t1, t2, w);
    ASSERT_NE(ref->solver->sph(), nullptr);
    const SphState st = ref->solver->sph()->save_state();
    EXPECT_EQ(st.cycles_run, 100) << "the forces were not held over 3 cycles each";
    EXPECT_EQ(st.held[0].size(), ref->model().particles.size());
    // and extrapolated through the last two evaluations, not merely held
    EXPECT_EQ(st.prev_held[0].size(), ref->model().particles.size());
    EXPECT_GT(w.max_active, 5);
  }
}

// (e) shells: a cortical-bone shell skin glued on a trabecular core (shared nodes), and a
// cortical plate clamped at one edge with its rotations, eroding (Johnson-Cook shells)
const std::string kShellScene = R"([scene]
title = "shells"

[run]
end_time = "1 ms"

[output]
history_interval = "0.5 us"

[materials.cortical]
library = "cortical_bone"

[materials.trabecular]
library = "trabecular_bone"

[parts.core]
material = "trabecular"
block = { origin = ["0 mm", "0 mm", "0 mm"], size = ["20 mm", "20 mm", "10 mm"], divisions = [3, 3, 2] }

[parts.cortex]
material = "cortical"
element = "shell"
thickness = "1 mm"
skin = "core"

[parts.plate]
material = "cortical"
element = "shell"
thickness = "0.5 mm"
plate = { origin = ["0 mm", "0 mm", "30 mm"], edge1 = ["40 mm", "0 mm", "0 mm"], edge2 = ["0 mm", "20 mm", "0 mm"], divisions = [8, 4] }

[node_sets.clamp]
part = "plate"
face = "x-"

[[boundary]]
node_set = "clamp"
type = "fixed"
rotations = "xyz"

[[initial_velocity]]
part = "plate"
velocity = ["0 m/s", "0 m/s", "80 m/s"]

[[initial_velocity]]
part = "core"
origin = ["10 mm", "10 mm", "5 mm"]
gradient = [["0 1/s", "0 1/s", "0 1/s"], ["0 1/s", "0 1/s", "0 1/s"], ["300 1/s", "0 1/s", "0 1/s"]]

[node_sets.tip]
part = "plate"
face = "x+"

[[history]]
quantity = "velocity"
node_set = "tip"
components = "z"
)";

TEST_F(CheckpointTest, ShellsWithRotationsAndErosionRestartBitwise) {
  for (auto [t1, t2] : {std::pair{1, 2}, std::pair{2, 1}}) {
    SCOPED_TRACE("threads " + std::to_string(t1) + " then " + std::to_string(t2));
    Window w;
    auto ref = restart_matches(kShellScene, 60, 80, t1, t2, w);
    ASSERT_EQ(ref->model().shells.size(), 2u);
    EXPECT_GT(ref->model().rot.size(), 0u);
    EXPECT_GT(w.eroded_n, 0) << "no shell eroded before the checkpoint";
    EXPECT_GT(w.eroded_end, w.eroded_n) << "no shell eroded after the checkpoint";
  }
}

TEST_F(CheckpointTest, RunModelStopAndRestartGivesTheUninterruptedHistories) {
  auto run = [&](std::int64_t stop, const std::string& restart, const std::string& ck) {
    BuiltScene scene = build_scene(read_scene_string(kContactScene, "scene.toml"));
    scene.options.max_cycles = 150;
    RunConfig cfg;
    cfg.threads = 2;
    cfg.checkpoint = ck;
    cfg.checkpoint_interval = 100e-6;
    cfg.scene_text = kContactScene;
    cfg.stop_at_cycle = stop;
    ModelRun r(scene, cfg);
    if (!restart.empty()) r.restart(restart);
    return r.run();
  };
  const RunResult full = run(-1, "", (dir_ / "full.h5").string());
  const RunResult part = run(70, "", (dir_ / "part.h5").string());
  EXPECT_TRUE(part.stopped);
  EXPECT_EQ(part.cycles, 71);
  const RunResult rest = run(-1, (dir_ / "part.h5").string(), (dir_ / "rest.h5").string());
  EXPECT_FALSE(rest.failed);
  EXPECT_EQ(rest.first_cycle, 71);
  EXPECT_EQ(rest.cycles, full.cycles);
  ASSERT_EQ(rest.histories.num_rows(), full.histories.num_rows());
  EXPECT_TRUE(same_doubles(rest.histories.data(), full.histories.data()));
  // the end checkpoints are the same state
  const h5::File a = h5::File::open((dir_ / "full.h5").string());
  const h5::File b = h5::File::open((dir_ / "rest.h5").string());
  EXPECT_EQ(a.attr_int("cycle"), b.attr_int("cycle"));
  for (const char* d : {"nodes/x", "nodes/vz", "hex/0000/sig_zz", "contact/surface/0001/ft"})
    EXPECT_TRUE(same_doubles(a.read<double>(d), b.read<double>(d))) << d;
}

TEST_F(CheckpointTest, BadFilesAreRefusedNamingTheFile) {
  Sim s(kPlasticScene, 1);
  s.steps(5);
  const std::string good = checkpoint(s, kPlasticScene, "good.h5");
  const std::string bytes = read_file(good);
  auto expect_refused = [&](const std::string& path, const std::string& word) {
    Sim fresh(kPlasticScene, 1);
    try {
      read_checkpoint(path, *fresh.solver, &fresh.hist, kPlasticScene);
      ADD_FAILURE() << path << " was accepted";
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(path), std::string::npos) << msg;
      EXPECT_NE(msg.find(word), std::string::npos) << msg;
    }
  };
  {
    const std::string p = (dir_ / "truncated.h5").string();
    std::ofstream(p, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    expect_refused(p, "");
  }
  {
    const std::string p = (dir_ / "garbage.h5").string();
    std::ofstream(p, std::ios::binary) << std::string(4096, 'x');
    expect_refused(p, "");
  }
  expect_refused((dir_ / "missing.h5").string(), "");
  {  // an HDF5 file that is not a checkpoint
    const std::string p = (dir_ / "other.h5").string();
    h5::write_atomically(p, [](h5::File& f) { f.set_attr("schema", "blunt.history"); });
    expect_refused(p, "not a blunt checkpoint");
  }
}

TEST_F(CheckpointTest, AnotherSceneOrModelIsRefused) {
  Sim s(kPlasticScene, 1);
  s.steps(5);
  const std::string path = checkpoint(s, kPlasticScene, "ck.h5");
  {  // another scene text (here: only the title differs)
    const std::string other = with(kPlasticScene, "JC block on a wall", "JC block on a floor");
    Sim fresh(other, 1);
    try {
      read_checkpoint(path, *fresh.solver, &fresh.hist, other);
      ADD_FAILURE() << "accepted for another scene";
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(path), std::string::npos) << msg;
      EXPECT_NE(msg.find("another scene"), std::string::npos) << msg;
      EXPECT_NE(msg.find("line 2"), std::string::npos) << msg;
    }
  }
  {  // the same text claimed for another model (a finer block): the counts differ
    const std::string finer = with(kPlasticScene, "divisions = [3, 3, 5]", "divisions = [3, 3, 6]");
    Sim fresh(finer, 1);
    try {
      read_checkpoint(path, *fresh.solver, &fresh.hist, kPlasticScene);
      ADD_FAILURE() << "accepted for another model";
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(path), std::string::npos) << msg;
      EXPECT_NE(msg.find("num_nodes"), std::string::npos) << msg;
    }
  }
}

TEST_F(CheckpointTest, AFailedRunWritesItsStateButItCannotBeRestarted) {
  // a fixed step 8 times the stable one, without erosion: the block blows up and inverts
  const std::string text =
      with(with(kPlasticScene, "end_time = \"1 ms\"", "end_time = \"1 ms\"\ntime_step = \"2 us\""),
           "failure_strain = 0.03\n", "");
  BuiltScene scene = build_scene(read_scene_string(text, "scene.toml"));
  RunConfig cfg;
  cfg.checkpoint = (dir_ / "checkpoint.h5").string();
  cfg.scene_text = text;
  const RunResult r = run_model(scene, cfg);
  ASSERT_TRUE(r.failed);
  EXPECT_EQ(r.checkpoint, (dir_ / "checkpoint_failed.h5").string());
  ASSERT_TRUE(fs::exists(r.checkpoint));
  EXPECT_FALSE(fs::exists(cfg.checkpoint));
  const h5::File f = h5::File::open(r.checkpoint);
  EXPECT_EQ(f.attr_string("status").rfind("failed: ", 0), 0u) << f.attr_string("status");
  Sim fresh(text, 1);
  EXPECT_THROW(read_checkpoint(r.checkpoint, *fresh.solver, &fresh.hist, text), InputError);
}

// ---- the command-line tool -------------------------------------------------------------------

using Proc = blunt::test::CommandResult;

class CheckpointCli : public CheckpointTest {
 protected:
  fs::path write_scene(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  Proc blunt(const std::string& args) const { return blunt::test::run_in(dir_, BLUNT_EXE, args); }
};

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

const std::string kCliScene =
    replaced(kContactScene, "end_time = \"5 ms\"", "end_time = \"0.4 ms\"");

TEST_F(CheckpointCli, StopAndRestartGiveTheUninterruptedHistories) {
  write_scene("s.toml", kCliScene);
  const Proc full = blunt("run s.toml -o full -q");
  ASSERT_EQ(full.rc, 0) << full.output;
  EXPECT_TRUE(fs::exists(dir_ / "full" / "checkpoint.h5"));
  const Proc part =
      blunt("run s.toml -o part -q --stop-at-cycle 30 --checkpoint-interval \"50 us\"");
  ASSERT_EQ(part.rc, 0) << part.output;
  EXPECT_NE(part.output.find("--restart"), std::string::npos) << part.output;
  ASSERT_TRUE(fs::exists(dir_ / "part" / "checkpoint.h5"));
  const Proc rest = blunt("run s.toml -o rest -q -t 2 --restart part/checkpoint.h5");
  ASSERT_EQ(rest.rc, 0) << rest.output;
  const std::string a = read_file(dir_ / "full" / "histories.csv");
  const std::string b = read_file(dir_ / "rest" / "histories.csv");
  EXPECT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == b) << "histories.csv differ";
  EXPECT_NE(read_file(dir_ / "rest" / "summary.txt").find("restarted from"), std::string::npos);
  // a checkpoint inside the output directory it is written to is read before being replaced
  const Proc again = blunt("run s.toml -o part -q --restart part/checkpoint.h5");
  ASSERT_EQ(again.rc, 0) << again.output;
  EXPECT_TRUE(read_file(dir_ / "part" / "histories.csv") == a);
}

// --end-time runs past the scene's end without changing the scene text, so a checkpoint taken
// before the scene's end continues to the new end bit for bit as a run that had --end-time from
// the start; one taken at the scene's end continues from there (its histories so far kept); an
// end time not after the checkpoint's time is refused.
TEST_F(CheckpointCli, EndTimeContinuesARunPastTheScenesEnd) {
  write_scene("s.toml", kCliScene);  // end_time 0.4 ms, histories every 1 us
  const auto run_ok = [&](const std::string& args) {
    const Proc p = blunt(args);
    EXPECT_EQ(p.rc, 0) << args << "\n" << p.output;
    return p.rc == 0;
  };
  ASSERT_TRUE(run_ok("run s.toml -o long -q --end-time \"0.6 ms\""));
  ASSERT_TRUE(run_ok("run s.toml -o part -q --stop-at-cycle 30"));
  ASSERT_TRUE(
      run_ok("run s.toml -o rest -q -t 2 --restart part/checkpoint.h5 --end-time \"0.6 ms\""));
  const std::string a = read_file(dir_ / "long" / "histories.csv");
  EXPECT_TRUE(a == read_file(dir_ / "rest" / "histories.csv")) << "histories.csv differ";
  const auto last_time = [&](const char* run) {  // the first column of the last row
    std::string text = read_file(dir_ / run / "histories.csv");
    while (!text.empty() && text.back() == '\n') text.pop_back();
    return std::stod(text.substr(text.rfind('\n') + 1));
  };
  EXPECT_NEAR(last_time("long"), 0.6e-3, 1e-12);
  // from the end of the scene's run to the new end: the rows up to 0.4 ms are the run's own
  ASSERT_TRUE(run_ok("run s.toml -o full -q"));
  ASSERT_TRUE(run_ok("run s.toml -o ext -q --restart full/checkpoint.h5 --end-time \"0.6 ms\""));
  const std::string f = read_file(dir_ / "full" / "histories.csv");
  const std::string e = read_file(dir_ / "ext" / "histories.csv");
  ASSERT_GT(e.size(), f.size());
  EXPECT_EQ(e.substr(0, f.size()), f);
  EXPECT_NEAR(last_time("ext"), 0.6e-3, 1e-12);
  // not after the checkpoint's time, or not a time
  const Proc early =
      blunt("run s.toml -o out -q --restart full/checkpoint.h5 --end-time \"0.3 ms\"");
  EXPECT_EQ(early.rc, 2) << early.output;
  EXPECT_NE(early.output.find("--end-time"), std::string::npos) << early.output;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  const Proc unit = blunt("run s.toml -o out -q --end-time \"0.6 mm\"");
  EXPECT_EQ(unit.rc, 2) << unit.output;
  EXPECT_NE(unit.output.find("--end-time"), std::string::npos) << unit.output;
}

TEST_F(CheckpointCli, BadCheckpointsExitWithCode2AndWriteNothing) {
  write_scene("s.toml", kCliScene);
  std::ofstream(dir_ / "bad.h5", std::ios::binary) << std::string(1000, '\0');
  const Proc bad = blunt("run s.toml -o out -q --restart bad.h5");
  EXPECT_EQ(bad.rc, 2) << bad.output;
  EXPECT_NE(bad.output.find("bad.h5"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  EXPECT_FALSE(fs::exists(dir_ / "out.partial"));
  const Proc missing = blunt("run s.toml -o out -q --restart nothere.h5");
  EXPECT_EQ(missing.rc, 2) << missing.output;
  EXPECT_NE(missing.output.find("nothere.h5"), std::string::npos) << missing.output;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  // a checkpoint of another scene
  ASSERT_EQ(blunt("run s.toml -o a -q --stop-at-cycle 5").rc, 0);
  write_scene("t.toml", with(kCliScene, "friction = 0.3", "friction = 0.35"));
  const Proc other = blunt("run t.toml -o out -q --restart a/checkpoint.h5");
  EXPECT_EQ(other.rc, 2) << other.output;
  EXPECT_NE(other.output.find("another scene"), std::string::npos) << other.output;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  EXPECT_FALSE(fs::exists(dir_ / "out.partial"));
  // a bad interval
  const Proc iv = blunt("run s.toml -o out -q --checkpoint-interval \"3 m\"");
  EXPECT_EQ(iv.rc, 2) << iv.output;
  write_scene("u.toml", with(kCliScene, "history_interval = \"1 us\"",
                             "history_interval = \"1 us\"\ncheckpoint_interval = \"-1 us\""));
  const Proc neg = blunt("check u.toml");
  EXPECT_EQ(neg.rc, 2) << neg.output;
  EXPECT_NE(neg.output.find("checkpoint_interval"), std::string::npos) << neg.output;
}

// SIGINT while running: a last checkpoint and the outputs, exit 130; resumed to a cycle K, the
// histories equal those of a run stopped at K without interruption.
TEST_F(CheckpointCli, InterruptWritesACheckpointToResumeFrom) {
  write_scene("s.toml", with(kCliScene, "end_time = \"0.4 ms\"", "end_time = \"1 s\""));
  const fs::path log = dir_ / "interrupted.txt";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    if (chdir(dir_.c_str()) != 0) _exit(120);
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    execl(BLUNT_EXE, BLUNT_EXE, "run", "s.toml", "-o", "int", "-q", static_cast<char*>(nullptr));
    _exit(121);
  }
  // wait until the time loop runs (its temporary output exists), then a little more
  for (int i = 0; i < 400 && !fs::exists(dir_ / "int.partial"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(pid, SIGINT);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << read_file(log);
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGINT) << read_file(log);
  EXPECT_NE(read_file(log).find("interrupted by signal 2"), std::string::npos) << read_file(log);
  ASSERT_TRUE(fs::exists(dir_ / "int" / "checkpoint.h5"));
  EXPECT_TRUE(fs::exists(dir_ / "int" / "histories.csv"));
  EXPECT_NE(read_file(dir_ / "int" / "summary.txt").find("interrupted"), std::string::npos);
  std::int64_t cycle = 0;
  {
    const h5::File f = h5::File::open((dir_ / "int" / "checkpoint.h5").string());
    cycle = f.attr_int("cycle");
  }
  const std::string stop = std::to_string(cycle + 25);
  const Proc ref = blunt("run s.toml -o ref -q --stop-at-cycle " + stop);
  ASSERT_EQ(ref.rc, 0) << ref.output;
  const Proc rest =
      blunt("run s.toml -o rest -q -t 2 --restart int/checkpoint.h5 --stop-at-cycle " + stop);
  ASSERT_EQ(rest.rc, 0) << rest.output;
  EXPECT_TRUE(read_file(dir_ / "ref" / "histories.csv") ==
              read_file(dir_ / "rest" / "histories.csv"));
}

}  // namespace
