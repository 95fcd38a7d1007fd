// SPH particles in the solver (issue 5): coupling with hex parts and rigid bodies through
// penalty contact (particles as slave points with a radius of half their spacing), in the
// energy balance and the histories; bad particle input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "engine/error.hpp"
#include "engine/executor.hpp"
#include "engine/solver.hpp"
#include "io/run.hpp"
#include "io/scene_reader.hpp"
#include "test_util.hpp"

namespace blunt {
namespace {

using test::history_column;
using test::same_bits;
using test::with;

std::string scene_path(const char* name) {
  return std::string(BLUNT_SOURCE_DIR) + "/scenes/" + name;
}

// The total momentum of the nodes and the particles (kg m/s, z component).
double momentum_z(const Model& m) {
  double p = 0.0;
  for (std::size_t i = 0; i < m.num_nodes(); ++i) p += m.nodes.mass[i] * m.nodes.vz[i];
  for (std::size_t i = 0; i < m.particles.size(); ++i) p += m.particles.mass[i] * m.particles.vz[i];
  return p;
}

// A gel particle block striking a free hex plate (scenes/sph_block_plate.toml): no particle
// centre gets through the plate's surface (the penetration stays below the particle radius),
// momentum is conserved to round-off, the plate is set moving, the energy balance holds to
// 1.5 % of the impact energy, and 1 and 2 threads agree bitwise.
TEST(SphCoupling, ParticleBlockStrikesAHexPlate) {
  const SceneSpec spec = read_scene_file(scene_path("sph_block_plate.toml"));
  BuiltScene a = build_scene(spec), b = build_scene(spec);
  ASSERT_EQ(a.model.particles.size(), 512u);
  const double p0 = momentum_z(a.model), e0 = 0.5 * 512 * 8e-6 * 4.0;
  ASSERT_LT(p0, 0.0);
  Executor ex1(1), ex2(2);
  Solver s1(a.model, ex1, a.options), s2(b.model, ex2, b.options);
  double pen = 0.0;
  for (;;) {
    s1.step();
    s2.step();
    pen = std::max(pen, s1.contact_max_penetration());
    if (s1.finished()) break;
  }
  EXPECT_GT(pen, 0.0);
  EXPECT_LT(pen, 1e-3);  // the radius: the centres stay outside
  EXPECT_NEAR(momentum_z(a.model) / p0, 1.0, 1e-10);
  double plate = 0.0;
  for (std::size_t i = 0; i < a.model.num_nodes(); ++i)
    plate += a.model.nodes.mass[i] * a.model.nodes.vz[i];
  EXPECT_LT(plate, 0.3 * p0);  // the plate took a good part of it
  const EnergyBalance e = s1.energy();
  EXPECT_GT(e.sph_internal, 0.0);
  EXPECT_LT(std::abs(e.error), 0.015 * e0);
  EXPECT_TRUE(same_bits(a.model.particles.z, b.model.particles.z));
  EXPECT_TRUE(same_bits(a.model.nodes.z, b.model.nodes.z));
}

// The same strike with the particles' forces evaluated every 4 solver cycles at most
// (SphOptions::subcycles), extrapolated in between, which they may be (the plate's hexahedra set
// a step below the particles' own); the particles still move every cycle under them and the
// contact. The forces are still pairwise opposite, so momentum stays conserved to round-off; no
// particle gets through; the energy balance holds as tightly; 1 and 2 threads agree bitwise; and
// the motion is that of the run evaluating every cycle, to a small fraction of the particle
// spacing.
TEST(SphCoupling, SubcycledParticlesStrikeTheHexPlateAsWhenEvaluatedEveryCycle) {
  // the plate in resin, whose step is about 1/30 of the particles' (as the ribs' is in the
  // thorax), so that every interval can be the 4 cycles asked for
  std::ifstream in(scene_path("sph_block_plate.toml"));
  std::stringstream text;
  text << in.rdbuf();
  SceneSpec spec = read_scene_string(
      with(text.str(), "library = \"sebs_muscle\"", "library = \"resin_bone\""), "plate.toml");
  BuiltScene ref = build_scene(spec);
  spec.sph.subcycles = 4;
  BuiltScene a = build_scene(spec), b = build_scene(spec);
  ASSERT_EQ(a.model.sph_options.subcycles, 4);
  const double p0 = momentum_z(a.model), e0 = 0.5 * 512 * 8e-6 * 4.0;
  Executor ex1(1), ex2(2);
  Solver sr(ref.model, ex1, ref.options), s1(a.model, ex1, a.options), s2(b.model, ex2, b.options);
  double pen = 0.0;
  std::int64_t cycles = 0;
  while (!sr.finished()) sr.step();
  for (;;) {
    s1.step();
    s2.step();
    ++cycles;
    pen = std::max(pen, s1.contact_max_penetration());
    if (s1.finished()) break;
  }
  ASSERT_TRUE(s2.finished());
  ASSERT_NE(s1.sph(), nullptr);
  // the forces were held: one evaluation in 4 cycles
  const std::int64_t evals = s1.sph()->save_state().cycles_run;
  EXPECT_EQ(evals, (cycles + 3) / 4);
  EXPECT_GT(pen, 0.0);
  EXPECT_LT(pen, 1e-3);
  EXPECT_NEAR(momentum_z(a.model) / p0, 1.0, 1e-10);
  const EnergyBalance e = s1.energy();
  EXPECT_GT(e.sph_internal, 0.0);
  EXPECT_LT(std::abs(e.error), 0.015 * e0);
  EXPECT_TRUE(same_bits(a.model.particles.z, b.model.particles.z));
  EXPECT_TRUE(same_bits(a.model.nodes.z, b.model.nodes.z));
  // the same motion: the plate's momentum and every particle (by id: the store is sorted by
  // cell in both) within 2 % and 2 % of the 2 mm spacing
  double plate_ref = 0.0, plate = 0.0;
  for (std::size_t i = 0; i < a.model.num_nodes(); ++i) {
    plate_ref += ref.model.nodes.mass[i] * ref.model.nodes.vz[i];
    plate += a.model.nodes.mass[i] * a.model.nodes.vz[i];
  }
  EXPECT_NEAR(plate / plate_ref, 1.0, 0.02);
  std::map<std::int64_t, std::size_t> at;
  for (std::size_t i = 0; i < ref.model.particles.size(); ++i)
    at[ref.model.particles.ext_id[i]] = i;
  double dmax = 0.0;
  for (std::size_t i = 0; i < a.model.particles.size(); ++i) {
    const std::size_t j = at.at(a.model.particles.ext_id[i]);
    const double dx = a.model.particles.x[i] - ref.model.particles.x[j];
    const double dy = a.model.particles.y[i] - ref.model.particles.y[j];
    const double dz = a.model.particles.z[i] - ref.model.particles.z[j];
    dmax = std::max(dmax, std::sqrt(dx * dx + dy * dy + dz * dz));
  }
  EXPECT_LT(dmax, 0.02 * 2e-3);
}

const char* const kConfined = R"(
[scene]
title = "confined SPH block compressed by a rigid plate"
[run]
end_time = "3 ms"
[output]
history_interval = "20 us"
[materials.gel]
model = "elastic"
density = "1000 kg/m^3"
young_modulus = "1 MPa"
poisson_ratio = 0.3
[particles.block]
material = "gel"
spacing = "2 mm"
box = { min = ["0 mm", "0 mm", "0 mm"], max = ["20 mm", "20 mm", "20 mm"] }
[rigid.floor]
shape = "plane"
centre = ["0 mm", "0 mm", "0 mm"]
normal = [0, 0, 1]
fixed = true
[rigid.xmin]
shape = "plane"
centre = ["0 mm", "0 mm", "0 mm"]
normal = [1, 0, 0]
fixed = true
[rigid.xmax]
shape = "plane"
centre = ["20 mm", "0 mm", "0 mm"]
normal = [-1, 0, 0]
fixed = true
[rigid.ymin]
shape = "plane"
centre = ["0 mm", "0 mm", "0 mm"]
normal = [0, 1, 0]
fixed = true
[rigid.ymax]
shape = "plane"
centre = ["0 mm", "20 mm", "0 mm"]
normal = [0, -1, 0]
fixed = true
[rigid.press]
shape = "plane"
centre = ["0 mm", "0 mm", "20 mm"]
normal = [0, 0, -1]
mass = "100 kg"
velocity = ["0 m/s", "0 m/s", "-0.3 m/s"]
translate = "z"
[sph]
gradient_correction = true
)";

// A block of particles in a frictionless rigid box, compressed by a heavy plate (uniaxial
// strain): the plate's force over the area follows sigma = M eps, M = K + 4/3 G, within 5 %
// once the waves have run through the block a few times (the plate's mass makes its speed
// nearly constant; the SPH lattice is 10 particles across).
TEST(SphCoupling, ConfinedBlockCompressedByARigidPlate) {
  std::string text = kConfined;
  for (const char* w : {"floor", "xmin", "xmax", "ymin", "ymax", "press"})
    text += std::string("[[contact]]\nmaster = \"") + w + "\"\nslave_particles = \"block\"\n";
  BuiltScene s = build_scene(read_scene_string(text, "confined.toml"));
  const ParticleStore& ps = s.model.particles;
  ASSERT_EQ(ps.size(), 1000u);
  Executor ex(1);
  Solver solver(s.model, ex, s.options);
  const double young = 1e6, nu = 0.3;
  const double mod = young * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu));
  // The strain from the particles' density (in uniaxial strain 1 - rho0 / rho): the plate's
  // travel also includes the penalty springs at both ends (about 20 % of the compliance here),
  // and the boundary layers of a 10-particle lattice, with part of their neighbours missing,
  // are softer (their spacing shrinks 15 % more than the interior's). The stress from the
  // plate's force over the area; the mean over the last third (the oscillations about the
  // quasi-static line average out).
  double ratio = 0.0;
  int count = 0;
  for (;;) {
    solver.step();
    if (solver.time() > 2e-3) {
      double rho = 0.0;
      int n = 0;
      for (std::size_t i = 0; i < ps.size(); ++i) {
        const double c[3] = {ps.x[i], ps.y[i], ps.z[i]};
        bool inner = true;
        for (double v : c) inner = inner && v > 3e-3 && v < 16e-3;
        if (inner) rho += ps.rho[i], ++n;
      }
      const double eps = 1.0 - 1000.0 / (rho / n);
      ratio += (s.model.rigid_bodies[5].force[2] / 4e-4) / (mod * eps);
      ++count;
    }
    if (solver.finished()) break;
  }
  ASSERT_GT(count, 10);
  ratio /= count;
  EXPECT_NEAR(ratio, 1.0, 0.05);
  EXPECT_LT(std::abs(solver.energy().relative_error), 0.02);
}

TEST(SphCoupling, BadInput) {
  const std::string base = test::read_file(scene_path("sph_block_plate.toml"));
  auto expect_error = [](const std::string& text, const std::string& what) {
    try {
      build_scene(read_scene_string(text, "bad.toml"));
      ADD_FAILURE() << "no error for " << what;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bad.toml"), std::string::npos) << e.what();
    }
  };
  expect_error(with(base, "spacing = \"2 mm\"", "spacing = \"2 m/s\""), "spacing");
  expect_error(with(base, "material = \"mediastinum\"", "material = \"jelly\""),
               "unknown material 'jelly'");
  expect_error(with(base, "slave_particles = \"gel\"", "slave_particles = \"gell\""),
               "unknown particle set 'gell'");
  expect_error(with(base, "box = { min",
                    "ellipsoid = { centre = [0, 0, 0], semi_axes = [0, 0, 0] }\nbox = { min"),
               "exactly one of 'box' or 'ellipsoid'");
  expect_error(with(base, "max = [\"8 mm\", \"8 mm\", \"16.5 mm\"]",
                    "max = [\"-8 mm\", \"8 mm\", \"16.5 mm\"]"),
               "holds no lattice point");
}

}  // namespace
}  // namespace blunt
