// Rigid impactors and penalty contact (issue 4): the analytic shapes' gaps and normals, exterior
// surfaces, a bar striking a rigid wall against the 1-D wave solution, the Bir projectile on a
// gel block (impulse = momentum change, energy balance, serial = threads), Hertz impact,
// friction, two bars colliding, a block stack, erosion, ties, and bad contact input.
#include <gtest/gtest.h>

#include <limits>

#include <cmath>
#include <cstring>
#include <string>

#include "engine/contact.hpp"
#include "engine/error.hpp"
#include "engine/executor.hpp"
#include "engine/solver.hpp"
#include "io/run.hpp"
#include "io/scene_reader.hpp"
#include "scenes/block.hpp"
#include "scenes/shapes.hpp"
#include "test_util.hpp"

namespace blunt {
namespace {

using test::history_column;
using test::same_bits;

std::string scene_path(const char* name) {
  return std::string(BLUNT_SOURCE_DIR) + "/scenes/" + name;
}

TEST(RigidGap, PlaneSphereCylinder) {
  Vec3<double> n;
  RigidShape plane;
  plane.axis = {0.0, 0.0, 1.0};
  EXPECT_DOUBLE_EQ(rigid_gap(plane, {0, 0, 1}, {5, 3, 0.5}, n), -0.5);
  EXPECT_DOUBLE_EQ(n.z, 1.0);
  RigidShape sphere;
  sphere.kind = RigidShapeKind::Sphere;
  sphere.radius = 2.0;
  EXPECT_NEAR(rigid_gap(sphere, {1, 0, 0}, {1, 3, 4}, n), 3.0, 1e-15);
  EXPECT_NEAR(n.y, 0.6, 1e-15);
  EXPECT_NEAR(n.z, 0.8, 1e-15);
  RigidShape cyl;  // radius 1, length 4 (H = 2), edge radius 0.25, axis x
  cyl.kind = RigidShapeKind::Cylinder;
  cyl.axis = {1.0, 0.0, 0.0};
  cyl.radius = 1.0;
  cyl.half_length = 2.0;
  cyl.edge_radius = 0.25;
  // in front of the end face, on the side, inside near the face, and off the rounded edge
  EXPECT_NEAR(rigid_gap(cyl, {0, 0, 0}, {2.5, 0.2, 0}, n), 0.5, 1e-15);
  EXPECT_NEAR(n.x, 1.0, 1e-15);
  EXPECT_NEAR(rigid_gap(cyl, {0, 0, 0}, {0.3, 0, 1.4}, n), 0.4, 1e-15);
  EXPECT_NEAR(n.z, 1.0, 1e-15);
  EXPECT_NEAR(rigid_gap(cyl, {0, 0, 0}, {1.9, 0, 0.1}, n), -0.1, 1e-15);
  EXPECT_NEAR(n.x, 1.0, 1e-15);
  // the edge's torus centre line is at x = 1.75, rho = 0.75; a point 0.5 out along 45 degrees
  const double s = 0.5 / std::sqrt(2.0);
  EXPECT_NEAR(rigid_gap(cyl, {0, 0, 0}, {1.75 + s, 0.75 + s, 0}, n), 0.25, 1e-14);
  EXPECT_NEAR(n.x, 1.0 / std::sqrt(2.0), 1e-14);
  EXPECT_NEAR(n.y, 1.0 / std::sqrt(2.0), 1e-14);
}

// The spherified-cube ball mesh (scenes/shapes.hpp): valid elements, the volume of the ball.
TEST(Shapes, BallMeshVolume) {
  ModelBuilder b;
  const int p =
      b.add_part("ball", "elastic", ElasticParams::from_young(1000, 1e6, 0.3), HexControl{});
  add_ball(b, p, {0.0, 0.0, 0.0}, 0.01, 12);
  const Model m = b.build();  // throws on an inverted element
  double vol = 0.0;
  for (std::size_t e = 0; e < m.groups[0].num_elem; ++e) vol += m.groups[0].vol[e];
  EXPECT_NEAR(vol / (4.0 / 3.0 * M_PI * 1e-6), 1.0, 0.02);
}

TEST(Contact, ExteriorNodesOfABlock) {
  HexControl ctl;
  const Model m =
      make_block_model({4, 3, 2}, {0.4, 0.3, 0.2}, ElasticParams::from_young(1000, 1e6, 0.3), ctl);
  // every node but the (4-1)(3-1)(2-1) interior ones
  EXPECT_EQ(exterior_nodes(m, {0}).size(), m.num_nodes() - 3u * 2u * 1u);
}

// A steel bar (nu = 0) at 10 m/s onto a fixed rigid plane: contact stress rho c_bar v, contact
// time 2 L / c_bar, rebound at +10 m/s (verification.md), each within 5 %; energy to 1 %.
TEST(Contact, BarStrikingARigidWall) {
  BuiltScene s = build_scene(read_scene_file(scene_path("bar_wall.toml")));
  const RunResult r = run_model(s, RunConfig{});
  ASSERT_FALSE(r.failed) << r.failure;
  const double rho = 7850.0, c = std::sqrt(210e9 / rho), v = 10.0, len = 0.1;
  const auto t = history_column(r.histories, "time");
  const auto f = history_column(r.histories, "wall.Fz");
  const auto sig = history_column(r.histories, "middle.szz");
  const auto vel = history_column(r.histories, "all.vz");
  double t_on = -1.0, t_off = -1.0, s_min = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (f[i] != 0.0) {
      if (t_on < 0.0) t_on = t[i];
      t_off = t[i];
    }
    s_min = std::min(s_min, sig[i]);
  }
  EXPECT_NEAR(-s_min / (rho * c * v), 1.0, 0.05);
  EXPECT_NEAR((t_off - t_on) / (2.0 * len / c), 1.0, 0.05);
  EXPECT_NEAR(vel.back() / v, 1.0, 0.05);
  const auto err = history_column(r.histories, "E_error");
  for (double e : err) EXPECT_LT(std::abs(e), 0.01 * 0.5 * 0.0785 * v * v);
}

// The Bir case-A and case-C projectiles on a gel block, and case A's on the bonded pad of the
// mesh study (scenes/pad_punch.toml): the impulse of the contact force equals the projectile's
// momentum change (1 %), the energy balance holds (2 % of the impact energy for case A; 5 % for
// case C, whose 60 m/s crushes the coarse gel's first layers), and 1 and 2 threads give the same
// bits.
struct ProjectileCase {
  const char* scene;
  double mass, speed, energy_tolerance;
};
class Projectile : public ::testing::TestWithParam<ProjectileCase> {};
TEST_P(Projectile, OnGelBlock) {
  const ProjectileCase pc = GetParam();
  const SceneSpec spec = read_scene_file(scene_path(pc.scene));
  BuiltScene a = build_scene(spec), b = build_scene(spec);
  RunConfig c1, c2;
  c2.threads = 2;
  const RunResult r1 = run_model(a, c1), r2 = run_model(b, c2);
  ASSERT_FALSE(r1.failed) << r1.failure;
  const auto t = history_column(r1.histories, "time");
  const auto f = history_column(r1.histories, "projectile.Fz");
  const auto v = history_column(r1.histories, "projectile.vz");
  double impulse = 0.0;
  for (std::size_t i = 0; i + 1 < t.size(); ++i)
    impulse += 0.5 * (f[i] + f[i + 1]) * (t[i + 1] - t[i]);
  const double dp = pc.mass * (v.back() - v.front());
  EXPECT_GT(dp, 0.1 * pc.mass * pc.speed);  // it was slowed down
  EXPECT_NEAR(impulse / dp, 1.0, 0.01);
  EXPECT_LT(std::abs(r1.final_energy.error), pc.energy_tolerance * 0.5 * pc.mass * pc.speed * pc.speed);
  EXPECT_TRUE(same_bits(a.model.nodes.x, b.model.nodes.x));
  EXPECT_TRUE(same_bits(a.model.nodes.vz, b.model.nodes.vz));
  EXPECT_EQ(a.model.rigid_bodies[0].x[2], b.model.rigid_bodies[0].x[2]);
  EXPECT_EQ(r1.final_energy.contact, r2.final_energy.contact);
}
INSTANTIATE_TEST_SUITE_P(Contact, Projectile,
                         ::testing::Values(ProjectileCase{"projectile_block.toml", 0.14, 20.0, 0.02},
                                           ProjectileCase{"projectile_c_block.toml", 0.03, 60.0, 0.05},
                                           // a quarter model: a quarter of the mass and force
                                           ProjectileCase{"pad_punch.toml", 0.035, 20.0, 0.02}));

// Hertz impact (verification.md): R = 10 mm, steel, 1 m/s: peak force 2310 N, contact time
// 52.4 us. Hertz's solution depends on the two bodies only through E* and R, so the test swaps
// their roles: a rigid sphere of the steel ball's mass strikes an elastic steel flat (the same
// E* = E / (1 - nu^2) when the other body is rigid). Quarter model (symmetry planes x = 0 and
// y = 0), 10 mm deep with a fixed base, graded (x 1.35) from 50 um cells under the contact (the
// contact radius is 0.42 mm); penalty 1: scenes/hertz.toml. Measured (peak force, contact time
// against Hertz): 80 um, penalty 0.5: -4.4 %, +6.6 %; 80 um, 1: -2.6 %, +3.0 %; 50 um, 0.5: -1.9 %,
// +3.7 %; 50 um, 1: -0.8 %, +1.5 %; 35 um, 2: -0.3 %, 0.0 %; 25 um, 2: +0.5 %, -0.4 %.
TEST(Contact, HertzImpact) {
  BuiltScene s = build_scene(read_scene_file(scene_path("hertz.toml")));
  const RunResult r = run_model(s, RunConfig{});
  ASSERT_FALSE(r.failed) << r.failure;
  const auto t = history_column(r.histories, "time");
  const auto f = history_column(r.histories, "ball.Fz");
  double f_max = 0.0, t_on = -1.0, t_off = -1.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    f_max = std::max(f_max, 4.0 * f[i]);  // the quarter model's force
    if (f[i] > 0.0 && t_on < 0.0) t_on = t[i];
    if (f[i] > 0.0) t_off = t[i];
  }
  EXPECT_NEAR(f_max / 2310.0, 1.0, 0.05);
  EXPECT_NEAR((t_off - t_on) / 52.4e-6, 1.0, 0.05);
  // it bounces back with nearly all its speed (the waves in the flat carry the rest)
  EXPECT_GT(history_column(r.histories, "ball.vz").back(), 0.95);
  EXPECT_LT(std::abs(r.final_energy.error), 0.01 * 0.5 * 8.2205e-3);
}

const char* const kFriction = R"(
[scene]
title = "block dragged over a rigid floor with friction"
[run]
end_time = "4 ms"
[output]
history_interval = "20 us"
[materials.rubber]
model = "elastic"
density = "1000 kg/m^3"
young_modulus = "10 MPa"
poisson_ratio = 0.3
[parts.block]
material = "rubber"
block = { origin = ["-10 mm", "-10 mm", "0 mm"], size = ["20 mm", "20 mm", "10 mm"], divisions = [4, 4, 2] }
[rigid.floor]
shape = "plane"
centre = ["0 mm", "0 mm", "0 mm"]
normal = [0, 0, 1]
fixed = true
[[contact]]
master = "floor"
slave_parts = "block"
friction = 0.3
[node_sets.top]
part = "block"
face = "z+"
[[boundary]]
node_set = "top"
type = "velocity"
velocity = ["1 m/s", "0 m/s", "-0.2 m/s"]
ramp_time = "1 ms"
[node_sets.base]
part = "block"
face = "z-"
[[history]]
quantity = "displacement"
node_set = "base"
components = "x"
[[history]]
quantity = "displacement"
node_set = "top"
components = "x"
)";

// Coulomb friction (the elastic-plastic tangential spring): a block pressed and dragged over a
// rigid floor. With mu = 0.3 it slides and the floor's tangential force is mu times its normal
// force (1 %); with mu = 2 it sticks (once pressed, its base moves by the spring's elastic slip
// only, a tenth of the top's motion);
// in both
// the energy balance holds to 0.1 % of the work done; 1 and 2 threads agree bitwise.
TEST(Contact, FrictionSlidesAndSticks) {
  for (const double mu : {0.3, 2.0}) {
    std::string text = test::with(kFriction, "friction = 0.3", "friction = " + std::to_string(mu));
    if (mu > 1.0) {  // pressed harder, dragged less: a shear-to-pressure ratio well below mu
      text = test::with(text, R"(["1 m/s", "0 m/s", "-0.2 m/s"])",
                        R"(["0.5 m/s", "0 m/s", "-1 m/s"])");
      text = test::with(text, "friction = ", "penalty = 2.0\nfriction = ");
    }
    const SceneSpec spec = read_scene_string(text, "friction.toml");
    BuiltScene a = build_scene(spec), b = build_scene(spec);
    RunConfig two;
    two.threads = 2;
    const RunResult r = run_model(a, RunConfig{}), r2 = run_model(b, two);
    ASSERT_FALSE(r.failed) << r.failure;
    const auto fx = history_column(r.histories, "floor.Fx");
    const auto fz = history_column(r.histories, "floor.Fz");
    double ratio_min = 1e9, ratio_max = 0.0;  // over the second half
    for (std::size_t i = fx.size() / 2; i < fx.size(); ++i) {
      ratio_min = std::min(ratio_min, fx[i] / -fz[i]);
      ratio_max = std::max(ratio_max, fx[i] / -fz[i]);
    }
    // the mean displacements of the base and the top over the second half
    const auto ub = history_column(r.histories, "base.ux");
    const auto ut = history_column(r.histories, "top.ux");
    const double u_base = ub.back() - ub[ub.size() / 2], u_top = ut.back() - ut[ut.size() / 2];
    EXPECT_GT(u_top, 0.7e-3);
    if (mu < 1.0) {
      EXPECT_NEAR(ratio_min / mu, 1.0, 0.01);
      EXPECT_NEAR(ratio_max / mu, 1.0, 0.01);
      EXPECT_GT(u_base, 0.5 * u_top);
    } else {
      EXPECT_LT(ratio_max, 0.9 * mu);
      // the base moves by the elastic slip of the tangential spring only (its stiffness is the
      // normal penalty's, and the base sinks about as far into the floor)
      EXPECT_LT(std::abs(u_base), 0.1 * u_top);
    }
    EXPECT_LT(std::abs(r.final_energy.error), 1e-3 * r.final_energy.external_work) << mu;
    EXPECT_TRUE(same_bits(a.model.nodes.x, b.model.nodes.x)) << mu;
    EXPECT_EQ(r.final_energy.contact, r2.final_energy.contact) << mu;
  }
}

// The same friction between deformable parts (node-to-segment, block nodes on the slab): a block
// dragged over a stiffer slab held at its base; while sliding, the base reaction's tangential
// impulse is mu times its normal impulse (2 %), and the energy balance holds (0.2 %). Both ways,
// the slab's nodes that the block's leading edge runs onto start with no stored friction and
// those its trailing edge leaves let go of their penalty energy: -4 % and 0.5 % then.
TEST(Contact, FrictionBetweenDeformableParts) {
  std::string text = test::with(kFriction, R"([rigid.floor]
shape = "plane"
centre = ["0 mm", "0 mm", "0 mm"]
normal = [0, 0, 1]
fixed = true
[[contact]]
master = "floor")",
                                R"([materials.stiff]
model = "elastic"
density = "1000 kg/m^3"
young_modulus = "100 MPa"
poisson_ratio = 0.3
[parts.slab]
material = "stiff"
block = { origin = ["-20 mm", "-20 mm", "-5 mm"], size = ["40 mm", "40 mm", "5 mm"], divisions = [6, 6, 1] }
[node_sets.slab_base]
part = "slab"
face = "z-"
[[boundary]]
node_set = "slab_base"
type = "fixed"
[[contact]]
master_parts = "slab"
two_way = false)");
  text = test::with(text, "quantity = \"displacement\"\nnode_set = \"top\"\ncomponents = \"x\"",
                    "quantity = \"reaction\"\nnode_set = \"slab_base\"\ncomponents = \"xz\"");
  BuiltScene s = build_scene(read_scene_string(text, "friction2.toml"));
  ASSERT_EQ(s.model.surface_contacts.size(), 1u);
  const RunResult r = run_model(s, RunConfig{});
  ASSERT_FALSE(r.failed) << r.failure;
  const auto fx = history_column(r.histories, "slab_base.Fx");
  const auto fz = history_column(r.histories, "slab_base.Fz");
  // the ratio of the impulses over the second half (the slab's inertia makes the ratio of the
  // base forces swing by +-5 % about mu from sample to sample); the reaction opposes the drag
  double ix = 0.0, iz = 0.0;
  for (std::size_t i = fx.size() / 2; i < fx.size(); ++i) {
    ix -= fx[i];
    iz += fz[i];
  }
  EXPECT_NEAR(ix / iz, 0.3, 0.006);
  EXPECT_LT(std::abs(r.final_energy.error), 2e-3 * r.final_energy.external_work);
}

// Initial penetrations: the middle block of the stack lowered 0.4 mm into the bottom one is
// reported (count, depth, node); initial_penetration = "remove" moves the slave nodes out at
// t = 0 and leaves none (the model is built again from the moved nodes).
TEST(Contact, InitialPenetrationsReportedAndRemoved) {
  const std::string base = test::read_file(scene_path("block_stack.toml"));
  std::string text = test::with(base, R"(origin = ["0 mm", "0 mm", "20 mm"])",
                                R"(origin = ["0 mm", "0 mm", "19.6 mm"])");
  BuiltScene a = build_scene(read_scene_string(text, "pen.toml"));
  const PenetrationReport r = surface_contact_penetrations(a.model, 0);
  EXPECT_EQ(r.count, 36);  // the middle block's 6 x 6 bottom nodes
  EXPECT_NEAR(r.depth, 0.4e-3, 1e-9);
  EXPECT_GT(r.node, 0);
  text = test::with(
      text, "master_parts = \"bottom\"\nslave_parts = \"middle\"",
      "master_parts = \"bottom\"\nslave_parts = \"middle\"\ninitial_penetration = \"remove\"");
  BuiltScene b = build_scene(read_scene_string(text, "pen.toml"));
  for (std::size_t c = 0; c < b.model.surface_contacts.size(); ++c)
    EXPECT_EQ(surface_contact_penetrations(b.model, c).count, 0) << c;
  // the slaves moved up onto the bottom block's face, which stayed where it was
  const NodeStore& n = b.model.nodes;
  for (std::size_t i = 0; i < n.size(); ++i)
    if (std::abs(n.z0[i] - 0.02) < 0.5e-3) {
      EXPECT_NEAR(n.z0[i], 0.02, 1e-12) << i;
    }
  EXPECT_THROW(
      build_scene(read_scene_string(test::with(text, "\"remove\"", "\"fix\""), "pen.toml")),
      InputError);
}

// Two identical steel bars (nu = 0) colliding at +-10 m/s through node-to-segment contact:
// momentum conserved to round-off, interface stress rho c v, contact time 2 L / c (from the
// swing of the mean velocity), velocities reversed, each within 5 %; 1 and 2 threads agree.
// The same with the penalty from the element stiffness (0.1 K A^2 / V) and with the larger of
// the two.
class TwoBars : public ::testing::TestWithParam<const char*> {};
TEST_P(TwoBars, Collide) {
  const std::string text =
      test::with(test::read_file(scene_path("bars_colliding.toml")), "slave_parts = \"upper\"",
                 std::string("slave_parts = \"upper\"\nstiffness = \"") + GetParam() + "\"");
  const SceneSpec spec = read_scene_string(text, "bars.toml");
  BuiltScene a = build_scene(spec), b = build_scene(spec);
  ASSERT_EQ(a.model.surface_contacts.size(), 2u);  // both ways
  RunConfig c2;
  c2.threads = 2;
  const RunResult r = run_model(a, RunConfig{}), r2 = run_model(b, c2);
  ASSERT_FALSE(r.failed) << r.failure;
  const double rho = 7850.0, c = std::sqrt(210e9 / rho), v = 10.0, len = 0.1, m = 0.0785;
  const auto t = history_column(r.histories, "time");
  const auto vu = history_column(r.histories, "upper.vz");
  const auto vl = history_column(r.histories, "lower.vz");
  const auto sig = history_column(r.histories, "upper_middle.szz");
  double t0 = -1.0, t1 = -1.0, s_min = 0.0, p_max = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t0 < 0.0 && vu[i] > -0.99 * v) t0 = t[i];
    if (t1 < 0.0 && vu[i] > 0.99 * v) t1 = t[i];
    s_min = std::min(s_min, sig[i]);
    p_max = std::max(p_max, std::abs(m * (vu[i] + vl[i])));
  }
  EXPECT_LT(p_max, 1e-10 * m * v);
  EXPECT_NEAR(-s_min / (rho * c * v), 1.0, 0.05);
  EXPECT_NEAR((t1 - t0) / 0.98 / (2.0 * len / c), 1.0, 0.05);  // 98 % of the swing
  EXPECT_NEAR(vu.back() / v, 1.0, 0.05);
  EXPECT_NEAR(vl.back() / -v, 1.0, 0.05);
  EXPECT_LT(std::abs(r.final_energy.error), 0.01 * m * v * v);
  EXPECT_TRUE(same_bits(a.model.nodes.x, b.model.nodes.x));
  EXPECT_EQ(r.final_energy.contact, r2.final_energy.contact);
}
INSTANTIATE_TEST_SUITE_P(Contact, TwoBars, ::testing::Values("mass", "element", "max"));

// Three gel blocks pressed together (touching, non-matching meshes): the surfaces do not sink
// into each other by more than a tenth of an element, the load goes through the stack, and the
// energy balance holds to 1 % of the work done by the press.
TEST(Contact, BlockStackPressedTogether) {
  BuiltScene s = build_scene(read_scene_file(scene_path("block_stack.toml")));
  ASSERT_EQ(s.model.surface_contacts.size(), 4u);
  Executor ex(1);
  Solver solver(s.model, ex, s.options);
  double pen = 0.0;
  std::int32_t active = 0;
  for (;;) {
    solver.step();
    pen = std::max(pen, solver.contact_max_penetration());
    active = std::max(active, solver.contact_active());
    if (solver.finished()) break;
  }
  EXPECT_GT(active, 20);
  EXPECT_GT(pen, 0.0);
  EXPECT_LT(pen, 0.5e-3);  // a tenth of the 5 mm element layer
  double base = 0.0;
  for (std::int32_t i : s.model.registry.node_sets[0].nodes)
    base += s.model.nodes.rz[static_cast<std::size_t>(i)];
  EXPECT_GT(base, 100.0);  // N: the press load reaches the base through both interfaces
  const EnergyBalance e = solver.energy();
  EXPECT_GT(e.external_work, 1.0);
  EXPECT_LT(std::abs(e.error), 0.01 * e.external_work);
}

// The solver's bound on the nodes' displacement between searches (SurfaceContact::drift) only
// skips checks that would have found no node moved by half the margin: the colliding bars (10 m/s
// each way, flying apart after the impact for 400 us: several searches) with the bound, and with
// it reset to "unknown" before every cycle (the exact check in every cycle), search at the same
// cycles and end with the same bits; the bound did skip checks.
TEST(Contact, DisplacementBoundSkipsOnlyChecksThatFindNoMove) {
  const SceneSpec spec = read_scene_string(
      test::with(test::read_file(scene_path("bars_colliding.toml")), "end_time = \"60 us\"",
                 "end_time = \"400 us\""),
      "bars.toml");
  BuiltScene a = build_scene(spec), b = build_scene(spec);
  Executor ex(1);
  Solver sa(a.model, ex, a.options), sb(b.model, ex, b.options);
  std::int64_t skipped = 0;
  for (int k = 0; !sa.finished(); ++k) {
    for (SurfaceContact& sc : sb.model().surface_contacts)
      sc.drift = std::numeric_limits<double>::infinity();
    for (const SurfaceContact& sc : sa.model().surface_contacts)
      skipped += sc.drift < 0.5 * sc.margin ? 1 : 0;
    sa.step();
    sb.step();
    for (std::size_t c = 0; c < a.model.surface_contacts.size(); ++c)
      ASSERT_EQ(a.model.surface_contacts[c].searches, b.model.surface_contacts[c].searches)
          << "contact " << c << ", cycle " << k;
  }
  EXPECT_GT(a.model.surface_contacts[0].searches, 3);
  EXPECT_GT(skipped, 100);
  EXPECT_TRUE(same_bits(a.model.nodes.x, b.model.nodes.x));
  EXPECT_TRUE(same_bits(a.model.nodes.vz, b.model.nodes.vz));
}

// Every element's sigma_xx within 1 % of the mean, and the mean a real load (> 100 MPa).
void expect_uniform_sxx(const Model& m) {
  double sum = 0.0, n = 0.0;
  for (const HexGroup& g : m.groups)
    for (std::size_t e = 0; e < g.num_elem; ++e) {
      sum += g.sig[0][e];
      n += 1.0;
    }
  const double mean = sum / n;
  EXPECT_GT(mean, 1e8);  // Pa: loaded
  for (const HexGroup& g : m.groups)
    for (std::size_t e = 0; e < g.num_elem; ++e)
      EXPECT_NEAR(g.sig[0][e] / mean, 1.0, 0.01) << m.describe_element(g.part, e);
}

// Tied patch test: non-matching meshes (2 x 2 master faces carrying 4 x 4 slave faces) tied at
// x = 50 mm and pulled quasi-statically transmit a uniform stress (every element within 1 % of
// the mean); the tied slaves stay on the master surface; the energy balance holds.
// Known limit (not asserted): when slave faces straddle the master's face edges (a 3 x 3 slave
// face on a 2 x 2 master face) the node-to-segment tie does not pass the patch test, since the
// slaves' forces reach the masters through master shape functions the slave mesh does not
// reproduce; the interface layer then deviated by up to 70 %.
TEST(Tie, NonMatchingMeshesTransmitAUniformStress) {
  BuiltScene s = build_scene(read_scene_file(scene_path("tied_patch.toml")));
  ASSERT_EQ(s.model.ties.size(), 1u);
  EXPECT_EQ(s.model.ties[0].slaves.size(), 25u);  // the slave face's 5 x 5 nodes
  const RunResult r = run_model(s, RunConfig{});
  ASSERT_FALSE(r.failed) << r.failure;
  expect_uniform_sxx(s.model);
  const NodeStore& nd = s.model.nodes;
  double xmin = 1e30, xmax = -1e30;  // the interface stays a plane x = const
  for (std::int32_t j : s.model.ties[0].slaves) {
    xmin = std::min(xmin, nd.x[static_cast<std::size_t>(j)]);
    xmax = std::max(xmax, nd.x[static_cast<std::size_t>(j)]);
  }
  EXPECT_GT(xmin, 0.05);  // stretched
  EXPECT_LT(xmax - xmin, 1e-6);
  EXPECT_LT(std::abs(r.final_energy.error), 1e-3 * r.final_energy.external_work);
}

// A tie across a gap within its tolerance keeps the gap (the slaves are not moved onto the
// masters, which would distort their elements): the same patch test with the slave block 0.5 mm
// away and a 1 mm tolerance transmits the same uniform stress, and the gap stays 0.5 mm.
TEST(Tie, GapWithinTheToleranceIsKept) {
  std::string text = test::read_file(scene_path("tied_patch.toml"));
  text = test::with(text, "origin = [\"50 mm\", \"0 mm\", \"0 mm\"]",
                    "origin = [\"50.5 mm\", \"0 mm\", \"0 mm\"]");
  text = test::with(text, "slave_parts = \"right\"", "slave_parts = \"right\"\ntolerance = \"1 mm\"");
  BuiltScene s = build_scene(read_scene_string(text, "tied_gap.toml"));
  ASSERT_EQ(s.model.ties.size(), 1u);
  ASSERT_EQ(s.model.ties[0].slaves.size(), 25u);
  for (std::int32_t j : s.model.ties[0].slaves)  // not moved at t = 0
    EXPECT_DOUBLE_EQ(s.model.nodes.x0[static_cast<std::size_t>(j)], 0.0505);
  const RunResult r = run_model(s, RunConfig{});
  ASSERT_FALSE(r.failed) << r.failure;
  expect_uniform_sxx(s.model);
  // the master face's nodes at x = 50 mm (left block) and the slaves: 0.5 mm apart throughout
  const NodeStore& nd = s.model.nodes;
  double xs = 0.0, xm = -1e30;
  for (std::int32_t j : s.model.ties[0].slaves) xs = nd.x[static_cast<std::size_t>(j)];
  for (std::size_t i = 0; i < nd.size(); ++i)
    if (std::abs(nd.x0[i] - 0.05) < 1e-9) xm = nd.x[i];
  EXPECT_NEAR(xs - xm, 5e-4, 1e-9);
  EXPECT_LT(std::abs(r.final_energy.error), 1e-3 * r.final_energy.external_work);
}

// An eroded element leaves the contact surface: with every element of the lower bar eroded
// (a Johnson-Cook bar whose alive flags are cleared), the upper bar passes through untouched.
// bars_colliding.toml with the lower bar of an erodible material (its elements are then marked
// eroded by the tests).
std::string eroded_bars_scene() {
  std::string text = test::read_file(scene_path("bars_colliding.toml"));
  text = test::with(text, "[parts.lower]\nmaterial = \"steel\"",
                    "[parts.lower]\nmaterial = \"brittle\"");
  return test::with(text, "[parts.upper]",
                    "[materials.brittle]\nmodel = \"johnson_cook\"\ndensity = \"7850 kg/m^3\"\n"
                    "young_modulus = \"210 GPa\"\npoisson_ratio = 0.0\nyield_stress = \"1 GPa\"\n"
                    "failure_strain = 0.5\n\n[parts.upper]");
}

TEST(Contact, ErodedElementsLeaveTheSurface) {
  BuiltScene s = build_scene(read_scene_string(eroded_bars_scene(), "eroded.toml"));
  HexGroup& lower = s.model.groups[1];
  ASSERT_GE(lower.alive_state, 0);
  for (std::size_t e = 0; e < lower.num_elem; ++e) lower.state(lower.alive_state, e) = 0.0;
  Executor ex(1);
  Solver solver(s.model, ex, s.options);
  // the upper bar's nodes must meet no face of the lower one at any cycle (the other direction,
  // the lower bar's loose nodes against the upper bar's faces, still acts)
  const SurfaceContact& upper_on_lower = s.model.surface_contacts[0];
  int hits = 0, cycles = 0;
  for (;;) {
    solver.step();
    ++cycles;
    for (std::int32_t h : upper_on_lower.hit) hits += h >= 0;
    if (solver.finished()) break;
  }
  EXPECT_GT(cycles, 100);
  EXPECT_EQ(hits, 0);
}

// A slave above a 20 mm square segment in the plane z = 0 (nodes of 1 g, the slave of 1 g),
// thickness 1 mm, margin 0.1 mm: the normal force of the narrow phase with the slave at height
// z moving at vz, dt = 1 us.
struct OneSegment {
  Model m;
  SurfaceContact c;
  OneSegment() {
    m.nodes.resize(5);
    const double xy[4][2] = {{-0.01, -0.01}, {0.01, -0.01}, {0.01, 0.01}, {-0.01, 0.01}};
    for (std::size_t i = 0; i < 4; ++i) {
      m.nodes.x[i] = xy[i][0];
      m.nodes.y[i] = xy[i][1];
    }
    for (std::size_t i = 0; i < 5; ++i) m.nodes.mass[i] = 1e-3;
    c.segments = {{0, 1, 2, 3}};
    c.slaves = {4};
    c.thickness = 1e-3;
    c.margin = 1e-4;
    surface_contact_search(m, c);
  }
  double force(double z, double vz) {
    m.nodes.z[4] = z;
    m.nodes.vz[4] = vz;
    surface_contact_planes(m, c);
    surface_contact_chunk(m, c, 0, static_cast<std::uint32_t>(c.active.size()), 1e-6, 1e-6);
    return c.hit[0] >= 0 ? c.hit_f[2] : 0.0;
  }
};

TEST(Contact, EntryDepthBeyondTheApproachIsNotReleasedAsABlast) {
  // k = penalty m_eff / dt^2 = 0.5 * 0.5 g / (1 us)^2; the growth of the penetration a step
  // may take: |v_n| dt, what the approach explains (no slack: engine/contact.cpp)
  const double k = 0.5 * 0.5e-3 / 1e-12, tol = 1e-9 * k, um = 1e-6;
  {  // an approach at 10 m/s (10 um per step): resisted from its whole depth
    OneSegment s;
    EXPECT_EQ(s.force(1.05e-3, -10.0), 0.0);
    EXPECT_NEAR(s.force(0.995e-3, -10.0), k * 5 * um, tol);
    EXPECT_NEAR(s.force(0.985e-3, -10.0), k * 15 * um, tol);
  }
  {  // at rest, 0.6 mm inside at once (a thick contact reaching over an edge, an uncovered
     // face): no force for the entry depth, only for what comes on top of it
    OneSegment s;
    EXPECT_EQ(s.force(0.4e-3, 0.0), 0.0);
    EXPECT_NEAR(s.force(0.39e-3, -10.0), k * 10 * um, tol);
    // backing out lowers the entry depth; coming back is resisted from there
    EXPECT_EQ(s.force(0.45e-3, 10.0), 0.0);
    EXPECT_NEAR(s.force(0.44e-3, -10.0), k * 10 * um, tol);
  }
  {  // in contact, then a jump of 0.5 mm in one step at 1 m/s (a move to a deeper face):
     // only the growth its approach explains is resisted
    OneSegment s;
    EXPECT_NEAR(s.force(0.9995e-3, -1.0), k * 0.5 * um, tol);
    EXPECT_NEAR(s.force(0.4995e-3, -1.0), k * 1.5 * um, tol);
  }
}

// A 10 mm steel cube striking a 2 mm steel shell plate (its mid-surface at z = 0) at 5 m/s,
// from above or from below (the contact takes both faces of each shell), or the plate falling
// on the cube (the plate's nodes as slaves, their faces half the thickness away).
std::string shell_contact_scene(bool from_below, bool shell_slaves) {
  const double z0 = from_below ? -11.05 : 1.05;  // the cube 0.05 mm from the plate's face
  const double v = from_below ? 5.0 : -5.0;
  std::string t = "[run]\nend_time = \"30 us\"\n\n"
                  "[materials.steel]\nmodel = \"elastic\"\ndensity = \"7850 kg/m^3\"\n"
                  "young_modulus = \"210 GPa\"\npoisson_ratio = 0.3\n\n"
                  "[parts.plate]\nmaterial = \"steel\"\nelement = \"shell\"\n"
                  "thickness = \"2 mm\"\nplate = { origin = [\"-20 mm\", \"-20 mm\", \"0 mm\"], "
                  "edge1 = [\"40 mm\", \"0 mm\", \"0 mm\"], edge2 = [\"0 mm\", \"40 mm\", \"0 mm\"], "
                  "divisions = [8, 8] }\n\n"
                  "[parts.cube]\nmaterial = \"steel\"\nblock = { origin = [\"-5 mm\", \"-5 mm\", \"" +
                  std::to_string(z0) + " mm\"], size = [\"10 mm\", \"10 mm\", \"10 mm\"], "
                  "divisions = [2, 2, 2] }\n\n[[contact]]\n";
  t += shell_slaves ? "master_parts = \"cube\"\nslave_parts = \"plate\"\n"
                    : "master_parts = \"plate\"\nslave_parts = \"cube\"\n";
  t += "two_way = false\n\n[[initial_velocity]]\npart = \"" +
       std::string(shell_slaves ? "plate" : "cube") + "\"\nvelocity = [\"0 m/s\", \"0 m/s\", \"" +
       std::to_string(shell_slaves ? -v : v) + " m/s\"]\n";
  return t;
}

TEST(Contact, ShellSegmentsOnBothSidesAtHalfTheirThickness) {
  for (const bool below : {false, true})
    for (const bool shell_slaves : {false, true}) {
      if (below && shell_slaves) continue;
      SCOPED_TRACE(std::string(below ? "from below" : "from above") +
                   (shell_slaves ? ", plate nodes as slaves" : ""));
      BuiltScene s = build_scene(read_scene_string(shell_contact_scene(below, shell_slaves), "s.toml"));
      ASSERT_EQ(s.model.surface_contacts.size(), 1u);
      Executor ex(1);
      Solver solver(s.model, ex, s.options);
      const NodeStore& n = s.model.nodes;
      const Part& cube = s.model.registry.parts[static_cast<std::size_t>(s.model.registry.find_part("cube"))];
      const Part& plate = s.model.registry.parts[static_cast<std::size_t>(s.model.registry.find_part("plate"))];
      auto momentum = [&] {
        double p = 0.0;
        for (std::size_t i = 0; i < n.size(); ++i) p += n.mass[i] * n.vz[i];
        return p;
      };
      const double p0 = momentum();
      double closest = 1e9;  // the cube's nearest approach to the plate's mid-surface, m
      for (int k = 0; !solver.finished(); ++k) {
        solver.step();
        double zc = below ? -1e9 : 1e9, zp = below ? 1e9 : -1e9;
        for (const std::int32_t i : cube.nodes)
          zc = below ? std::max(zc, n.z[static_cast<std::size_t>(i)]) : std::min(zc, n.z[static_cast<std::size_t>(i)]);
        for (const std::int32_t i : plate.nodes)
          zp = below ? std::min(zp, n.z[static_cast<std::size_t>(i)]) : std::max(zp, n.z[static_cast<std::size_t>(i)]);
        closest = std::min(closest, std::abs(zc - zp));
      }
      // the face is 1 mm from the mid-surface: the cube stops short of it, within a fraction of
      // the step's penetration, and never reaches the mid-surface
      EXPECT_GT(closest, 0.8e-3);
      EXPECT_LT(closest, 1.0e-3);
      // the struck part took a good share of the momentum, in the direction of the strike
      double pm = 0.0;
      for (const std::int32_t i : (shell_slaves ? cube : plate).nodes)
        pm += n.mass[static_cast<std::size_t>(i)] * n.vz[static_cast<std::size_t>(i)];
      EXPECT_GT(pm / p0, 0.1);
      EXPECT_NEAR(momentum(), p0, 1e-10 * std::abs(p0));
      EXPECT_LT(std::abs(solver.energy().relative_error), 0.02);
    }
}

// A finely meshed soft pad (8 x 8 x 2 cells) dropped at 5 m/s onto a stiff base of a single
// brick, which is wider than the pad: the base's top face has only its four corner nodes, all
// outside the pad's footprint. With the base's nodes as the only slaves (one way) nothing stops
// the pad, which goes through the base's face; two way, the pad's nodes are slaves on that face
// too and stop on it. This is the thorax's muscle on its coarse bones at a fine ring
// ([thorax] muscle_contact; bench/README.md, "The soft-tissue mesh and the muscle's contact
// with the bones").
std::string fine_on_coarse_scene(bool two_way) {
  std::string t =
      "[run]\nend_time = \"300 us\"\n\n"
      "[materials.steel]\nmodel = \"elastic\"\ndensity = \"7850 kg/m^3\"\n"
      "young_modulus = \"210 GPa\"\npoisson_ratio = 0.3\n\n"
      "[materials.gel]\nmodel = \"elastic\"\ndensity = \"1000 kg/m^3\"\n"
      "young_modulus = \"10 MPa\"\npoisson_ratio = 0.45\n\n"
      "[parts.base]\nmaterial = \"steel\"\nblock = { origin = [\"-10 mm\", \"-10 mm\", "
      "\"-10 mm\"], size = [\"20 mm\", \"20 mm\", \"10 mm\"], divisions = [1, 1, 1] }\n\n"
      "[parts.pad]\nmaterial = \"gel\"\nhourglass = { form = \"stiffness\", coefficient = 0.1 }\n"
      "block = { origin = [\"-8 mm\", \"-8 mm\", \"0.05 mm\"], "
      "size = [\"16 mm\", \"16 mm\", \"4 mm\"], divisions = [8, 8, 2] }\n\n"
      "[node_sets.bottom]\npart = \"base\"\nface = \"z-\"\n\n"
      "[[boundary]]\nnode_set = \"bottom\"\ntype = \"fixed\"\n\n"
      "[[contact]]\nmaster_parts = \"pad\"\nslave_parts = \"base\"\n";
  t += std::string("two_way = ") + (two_way ? "true" : "false") + "\n\n";
  t += "[[initial_velocity]]\npart = \"pad\"\nvelocity = [\"0 m/s\", \"0 m/s\", \"-5 m/s\"]\n";
  return t;
}

// The plane test's AVX-512 loop (8 candidates at a time, engine/contact.cpp) against its scalar
// loop, stepped side by side: the same nodal forces every cycle, bit for bit. Three models that
// take every branch of the test: particles against the faces of a hex plate (many candidates per
// slave), a cube on a shell plate (faces half the thickness off the segment) and two bars
// colliding with the lower one eroded (its faces flagged off the surface). (The test is a
// conservative filter: a candidate kept by mistake is rejected by the projection after it, so
// what this catches is a candidate wrongly rejected or a field read wrongly.)
TEST(Contact, PlaneTestLanesGiveTheScalarLoopsBits) {
  const std::pair<std::string, std::string> scenes[] = {
      {"sph_block_plate.toml", test::read_file(scene_path("sph_block_plate.toml"))},
      {"shell plate", shell_contact_scene(false, false)},
      {"eroded bars", eroded_bars_scene()}};
  std::size_t most_candidates = 0;
  for (const auto& [name, text] : scenes) {
    SCOPED_TRACE(name);
    BuiltScene a = build_scene(read_scene_string(text, "a.toml"));
    BuiltScene b = build_scene(read_scene_string(text, "b.toml"));
    if (name == "eroded bars")
      for (BuiltScene* s : {&a, &b}) {
        HexGroup& lower = s->model.groups[1];
        ASSERT_GE(lower.alive_state, 0);
        for (std::size_t e = 0; e < lower.num_elem; ++e) lower.state(lower.alive_state, e) = 0.0;
      }
    Executor ex(1);
    Solver sa(a.model, ex, a.options), sb(b.model, ex, b.options);
    const NodeStore &na = a.model.nodes, &nb = b.model.nodes;
    int hits = 0;
    for (int cycle = 0; cycle < 400 && !sa.finished(); ++cycle) {
      g_contact_scalar_plane_test = false;
      sa.step();
      g_contact_scalar_plane_test = true;
      sb.step();
      g_contact_scalar_plane_test = false;
      ASSERT_TRUE(test::same_bits(na.fx, nb.fx) && test::same_bits(na.fy, nb.fy) &&
                  test::same_bits(na.fz, nb.fz))
          << "cycle " << cycle;
      for (const SurfaceContact& c : a.model.surface_contacts) {
        for (const std::int32_t h : c.hit) hits += h >= 0;
        for (std::size_t k = 0; k + 1 < c.cand_ptr.size(); ++k)
          most_candidates = std::max(most_candidates,
                                     static_cast<std::size_t>(c.cand_ptr[k + 1] - c.cand_ptr[k]));
      }
    }
    EXPECT_GT(hits, 0);  // contact acted in the cycles compared
  }
  // the lanes' loop ran (a slave with 8 candidates or more)
  EXPECT_GE(most_candidates, 8u);
}

TEST(Contact, FineMasterOnACoarseSlaveNeedsBothWays) {
  for (const bool two_way : {false, true}) {
    SCOPED_TRACE(two_way ? "two way" : "one way");
    BuiltScene s = build_scene(read_scene_string(fine_on_coarse_scene(two_way), "s.toml"));
    Executor ex(1);
    Solver solver(s.model, ex, s.options);
    const NodeStore& n = s.model.nodes;
    const Part& pad =
        s.model.registry.parts[static_cast<std::size_t>(s.model.registry.find_part("pad"))];
    double lowest = 1e9;  // the pad's lowest node over the run, m (the base's face: z = 0)
    double vz_end = 0.0;  // the pad's mean velocity at the end, m/s
    while (!solver.finished()) {
      solver.step();
      for (const std::int32_t i : pad.nodes) lowest = std::min(lowest, n.z[static_cast<std::size_t>(i)]);
    }
    for (const std::int32_t i : pad.nodes) vz_end += n.vz[static_cast<std::size_t>(i)];
    vz_end /= static_cast<double>(pad.nodes.size());
    if (two_way) {
      // stopped on the face within the penalty's penetration (micrometres), and bounced
      EXPECT_GT(lowest, -0.02e-3);
      EXPECT_GT(vz_end, 0.0);
      EXPECT_LT(std::abs(solver.energy().relative_error), 0.02);
    } else {
      // in 300 us at 5 m/s the pad moves 1.5 mm: with nothing to stop it, 1.4 mm into the base
      EXPECT_LT(lowest, -1.0e-3);
    }
  }
}

std::string error_of(const std::string& text) {
  try {
    read_scene_string(text, "c.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Contact, BadInputNamesTheKey) {
  const std::string base = test::read_file(scene_path("projectile_block.toml"));
  const std::string unknown = test::with(base, "master = \"projectile\"", "master = \"bullet\"");
  EXPECT_NE(error_of(unknown).find("c.toml:" + std::to_string(test::line_of(unknown, "bullet"))),
            std::string::npos)
      << error_of(unknown);
  EXPECT_NE(error_of(unknown).find("unknown rigid body 'bullet'"), std::string::npos);
  const std::string edge = test::with(base, "edge_radius = \"1 mm\"", "edge_radius = \"30 mm\"");
  EXPECT_NE(error_of(edge).find("edge_radius"), std::string::npos) << error_of(edge);
  const std::string mass = test::with(base, "mass = \"140 g\"", "mass = \"140 m\"");
  EXPECT_NE(error_of(mass).find("a mass"), std::string::npos) << error_of(mass);
  // a tie naming an unknown part, and one without slaves
  const std::string tie = test::read_file(scene_path("tied_patch.toml"));
  const std::string bad_part = test::with(tie, "slave_parts = \"right\"", "slave_parts = \"rite\"");
  EXPECT_NE(error_of(bad_part).find("c.toml:" + std::to_string(test::line_of(bad_part, "rite"))),
            std::string::npos)
      << error_of(bad_part);
  EXPECT_NE(error_of(bad_part).find("unknown part 'rite'"), std::string::npos);
  const std::string no_slave = test::with(tie, "slave_parts = \"right\"\n", "");
  EXPECT_NE(error_of(no_slave).find("slave_parts"), std::string::npos) << error_of(no_slave);
  // a tie whose slaves are all out of reach fails at build, naming the tie
  const std::string far = test::with(tie, "slave_parts = \"right\"",
                                     "slave_parts = \"right\"\ntolerance = \"0.001 mm\"");
  const std::string shifted = test::with(far, "origin = [\"50 mm\", \"0 mm\", \"0 mm\"]",
                                         "origin = [\"50.1 mm\", \"0 mm\", \"0 mm\"]");
  std::string msg;
  try {
    build_scene(read_scene_string(shifted, "c.toml"));
  } catch (const InputError& e) {
    msg = e.what();
  }
  EXPECT_NE(msg.find("c.toml:" + std::to_string(test::line_of(shifted, "[[tie]]"))),
            std::string::npos)
      << msg;
  EXPECT_NE(msg.find("tolerance"), std::string::npos) << msg;
}

}  // namespace
}  // namespace blunt
