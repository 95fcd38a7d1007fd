// Tests of io/scene_reader: a scene file (TOML) read into a SceneSpec in SI units, and the errors
// for bad input, each naming the file, the line and the key (design.md Sec. 8, "bad input").
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include "engine/error.hpp"
#include "engine/model.hpp"
#include "io/scene_reader.hpp"
#include "scenes/scene_spec.hpp"
#include "test_util.hpp"

namespace {

namespace fs = std::filesystem;
using blunt::test::line_of;
using blunt::test::read_file;
using blunt::test::with;

// A small valid scene with units on every quantity.
const std::string kScene = R"(# minimal scene
[scene]
title = "minimal"

[run]
end_time = "5 us"

[materials.steel]
model = "elastic"
density = "7850 kg/m^3"
young_modulus = "210 GPa"
poisson_ratio = 0.3

[parts.bar]
material = "steel"
block = { origin = ["0 mm", "0 mm", "0 mm"], size = ["100 mm", "20 mm", "20 mm"], divisions = [10, 2, 2] }

[node_sets.left]
part = "bar"
face = "x-"

[element_sets.all]
part = "bar"

[[initial_velocity]]
part = "bar"
velocity = ["-10 m/s", 0, 0]

[[boundary]]
node_set = "left"
type = "fixed"
dofs = "xz"

[[history]]
quantity = "velocity"
node_set = "left"
components = "xz"

[[history]]
quantity = "stress"
element_set = "all"
components = "xx xy"
)";

// Reads text and returns the InputError message (test failure when no InputError is thrown).
std::string error_of(const std::string& text, const std::string& name = "bad.toml") {
  try {
    blunt::read_scene_string(text, name);
  } catch (const blunt::InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not an InputError: " << e.what();
    return e.what();
  }
  ADD_FAILURE() << "the scene was accepted:\n" << text;
  return {};
}

// The message names file:line:, the key path and a telling word.
void expect_error(const std::string& msg, int line, const std::string& key, const std::string& word,
                  const std::string& file = "bad.toml") {
  ASSERT_GT(line, 0);
  const std::string where = file + ":" + std::to_string(line) + ":";
  EXPECT_EQ(msg.rfind(where, 0), 0u) << "expected to start with '" << where << "': " << msg;
  EXPECT_NE(msg.find("error"), std::string::npos) << msg;
  EXPECT_NE(msg.find(key), std::string::npos) << "key '" << key << "' missing: " << msg;
  EXPECT_NE(msg.find(word), std::string::npos) << "word '" << word << "' missing: " << msg;
}

TEST(SceneReader, MinimalSceneInSI) {
  const blunt::SceneSpec s = blunt::read_scene_string(kScene, "minimal.toml");
  EXPECT_EQ(s.file, "minimal.toml");
  EXPECT_EQ(s.title, "minimal");
  EXPECT_EQ(s.text, kScene);
  EXPECT_DOUBLE_EQ(s.end_time, 5e-6);
  EXPECT_DOUBLE_EQ(s.dt_safety, 0.9);

  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_EQ(s.materials[0].name, "steel");
  EXPECT_EQ(s.materials[0].model, "elastic");
  EXPECT_DOUBLE_EQ(s.materials[0].density, 7850.0);
  EXPECT_DOUBLE_EQ(s.materials[0].young, 210e9);
  EXPECT_DOUBLE_EQ(s.materials[0].poisson, 0.3);
  EXPECT_EQ(s.materials[0].loc.line, line_of(kScene, "[materials.steel]"));

  ASSERT_EQ(s.parts.size(), 1u);
  const blunt::PartSpec& p = s.parts[0];
  EXPECT_EQ(p.name, "bar");
  EXPECT_EQ(p.material, 0);
  ASSERT_TRUE(p.block.has_value());
  EXPECT_FALSE(p.mesh.has_value());
  EXPECT_DOUBLE_EQ(p.block->size[0], 0.1);
  EXPECT_DOUBLE_EQ(p.block->size[1], 0.02);
  EXPECT_DOUBLE_EQ(p.block->size[2], 0.02);
  EXPECT_DOUBLE_EQ(p.block->origin[0], 0.0);
  EXPECT_EQ(p.block->divisions, (std::array<int, 3>{10, 2, 2}));

  ASSERT_EQ(s.node_sets.size(), 1u);
  EXPECT_EQ(s.node_sets[0].name, "left");
  EXPECT_EQ(s.node_sets[0].select, blunt::NodeSetSpec::Select::Face);
  EXPECT_EQ(s.node_sets[0].face_axis, 0);
  EXPECT_FALSE(s.node_sets[0].face_max);
  EXPECT_EQ(s.node_sets[0].parts, std::vector<int>{0});

  ASSERT_EQ(s.initial_velocities.size(), 1u);
  EXPECT_EQ(s.initial_velocities[0].part, 0);
  EXPECT_EQ(s.initial_velocities[0].node_set, -1);
  EXPECT_DOUBLE_EQ(s.initial_velocities[0].field.velocity[0], -10.0);
  EXPECT_DOUBLE_EQ(s.initial_velocities[0].field.velocity[1], 0.0);
  EXPECT_DOUBLE_EQ(s.initial_velocities[0].field.velocity[2], 0.0);

  ASSERT_EQ(s.boundaries.size(), 1u);
  EXPECT_TRUE(s.boundaries[0].fixed);
  EXPECT_EQ(s.boundaries[0].node_set, 0);
  EXPECT_EQ(s.boundaries[0].dofs, blunt::kDofX | blunt::kDofZ);

  ASSERT_EQ(s.histories.size(), 2u);
  EXPECT_EQ(s.histories[0].kind, blunt::ProbeKind::Velocity);
  EXPECT_EQ(s.histories[0].set, 0);
  EXPECT_EQ(s.histories[0].components, (std::vector<int>{0, 2}));
  EXPECT_EQ(s.histories[1].kind, blunt::ProbeKind::Stress);
  EXPECT_EQ(s.histories[1].set, 0);
  EXPECT_EQ(s.histories[1].components, (std::vector<int>{0, 3}));  // xx, xy
  EXPECT_EQ(s.histories[1].loc.line, line_of(kScene, "quantity = \"stress\"") - 1);
}

TEST(SceneReader, MinimalSceneBuilds) {
  const blunt::BuiltScene b = blunt::build_scene(blunt::read_scene_string(kScene, "minimal.toml"));
  EXPECT_EQ(b.model.num_elements(), 40u);
  EXPECT_EQ(b.model.num_nodes(), 11u * 3u * 3u);
  ASSERT_EQ(b.model.registry.parts.size(), 1u);
  EXPECT_NEAR(b.model.registry.parts[0].mass, 7850.0 * 0.1 * 0.02 * 0.02, 1e-9);
  EXPECT_EQ(b.model.registry.node_sets[0].nodes.size(), 9u);  // the x- face of 3 x 3 nodes
  EXPECT_DOUBLE_EQ(b.options.t_end, 5e-6);
  EXPECT_DOUBLE_EQ(b.history_interval, 5e-9);  // end_time / 1000 by default
  EXPECT_EQ(b.probes.size(), 2u);
}

TEST(SceneReader, SIUnitsAcceptBareNumbers) {
  const std::string text = R"(
[scene]
units = "SI"
[run]
end_time = 5e-6
time_step = 1e-8
[materials.steel]
model = "elastic"
density = 7850
young_modulus = 2.1e11
poisson_ratio = 0.3
[parts.bar]
material = "steel"
block = { size = [0.1, 0.02, 0.02], divisions = [10, 2, 2] }
[[initial_velocity]]
part = "bar"
velocity = [-10, 0, 0.5]
)";
  const blunt::SceneSpec s = blunt::read_scene_string(text, "si.toml");
  EXPECT_DOUBLE_EQ(s.end_time, 5e-6);
  EXPECT_DOUBLE_EQ(s.dt_fixed, 1e-8);
  EXPECT_DOUBLE_EQ(s.materials[0].density, 7850.0);
  EXPECT_DOUBLE_EQ(s.materials[0].young, 2.1e11);
  EXPECT_DOUBLE_EQ(s.parts[0].block->size[0], 0.1);
  EXPECT_DOUBLE_EQ(s.parts[0].block->size[2], 0.02);
  EXPECT_DOUBLE_EQ(s.initial_velocities[0].field.velocity[0], -10.0);
  EXPECT_DOUBLE_EQ(s.initial_velocities[0].field.velocity[2], 0.5);
}

TEST(SceneReader, MmMsKgUnitsScaleBareNumbers) {
  const std::string text = R"(
[scene]
units = "mm-ms-kg"
[run]
end_time = 0.005
[materials.steel]
model = "elastic"
density = 7.85e-6
young_modulus = 210
poisson_ratio = 0.3
[parts.bar]
material = "steel"
block = { size = [100, 20, "2 cm"], divisions = [10, 2, 2] }
)";
  const blunt::SceneSpec s = blunt::read_scene_string(text, "mm.toml");
  EXPECT_NEAR(s.end_time, 5e-6, 1e-18);
  EXPECT_NEAR(s.materials[0].density, 7850.0, 1e-9);    // kg/mm^3 -> kg/m^3
  EXPECT_NEAR(s.materials[0].young, 210e9, 1e-3);       // GPa -> Pa
  EXPECT_NEAR(s.parts[0].block->size[0], 0.1, 1e-15);   // mm -> m
  EXPECT_NEAR(s.parts[0].block->size[2], 0.02, 1e-15);  // a unit still wins
}

const std::string kMeshScene = R"(
[run]
end_time = "1 us"

[materials.steel]
model = "elastic"
density = "7850 kg/m^3"
young_modulus = "210 GPa"
poisson_ratio = 0.3

[parts.cube]
material = "steel"

[parts.cube.mesh]
unit = "mm"
nodes = [
  [11, 0, 0, 0], [12, 10, 0, 0], [13, 10, 10, 0], [14, 0, 10, 0],
  [15, 0, 0, 10], [16, 10, 0, 10], [17, 10, 10, 10], [18, 0, 10, 10],
]
hexes = [
  [7, 11, 12, 13, 14, 15, 16, 17, 18],
]

[node_sets.top]
nodes = [15, 16, 17, 18]
)";

TEST(SceneReader, ExplicitMesh) {
  const blunt::SceneSpec s = blunt::read_scene_string(kMeshScene, "mesh.toml");
  ASSERT_EQ(s.parts.size(), 1u);
  ASSERT_TRUE(s.parts[0].mesh.has_value());
  EXPECT_FALSE(s.parts[0].block.has_value());
  const blunt::MeshSpec& m = *s.parts[0].mesh;
  EXPECT_EQ(m.node_ids, (std::vector<std::int64_t>{11, 12, 13, 14, 15, 16, 17, 18}));
  ASSERT_EQ(m.nodes.size(), 8u);
  EXPECT_DOUBLE_EQ(m.nodes[6][0], 0.01);  // node 17 at (10, 10, 10) mm
  EXPECT_DOUBLE_EQ(m.nodes[6][1], 0.01);
  EXPECT_DOUBLE_EQ(m.nodes[6][2], 0.01);
  EXPECT_DOUBLE_EQ(m.nodes[0][0], 0.0);
  EXPECT_EQ(m.hex_ids, std::vector<std::int64_t>{7});
  ASSERT_EQ(m.hexes.size(), 1u);
  EXPECT_EQ(m.hexes[0], (std::array<std::int64_t, 8>{11, 12, 13, 14, 15, 16, 17, 18}));
  EXPECT_EQ(s.node_sets[0].select, blunt::NodeSetSpec::Select::Ids);
  EXPECT_EQ(s.node_sets[0].ids, (std::vector<std::int64_t>{15, 16, 17, 18}));

  const blunt::BuiltScene b = blunt::build_scene(s);
  EXPECT_EQ(b.model.num_elements(), 1u);
  EXPECT_EQ(b.model.num_nodes(), 8u);
  EXPECT_NEAR(b.model.registry.parts[0].mass, 7850.0 * 1e-6, 1e-12);
  EXPECT_EQ(b.model.registry.node_sets[0].nodes.size(), 4u);
}

TEST(SceneReader, ShippedDemoScene) {
  const std::string path = std::string(BLUNT_SOURCE_DIR) + "/scenes/block_impact.toml";
  const blunt::SceneSpec s = blunt::read_scene_file(path);
  EXPECT_EQ(s.file, path);
  EXPECT_DOUBLE_EQ(s.end_time, 100e-6);
  EXPECT_DOUBLE_EQ(s.history_interval, 0.5e-6);
  ASSERT_EQ(s.parts.size(), 1u);
  EXPECT_EQ(s.parts[0].block->divisions, (std::array<int, 3>{100, 20, 20}));
  EXPECT_DOUBLE_EQ(s.parts[0].block->size[0], 0.2);
  EXPECT_EQ(s.histories.size(), 3u);
  EXPECT_FALSE(s.text.empty());
}

// ---- bad input -----------------------------------------------------------------------------

TEST(SceneReaderErrors, UnknownTopLevelKey) {
  const std::string text = "colour = \"red\"\n" + kScene;
  expect_error(error_of(text), 1, "colour", "unknown key");
}

TEST(SceneReaderErrors, UnknownTopLevelTable) {
  const std::string text = kScene + "\n[outputs]\nhistory_interval = \"1 us\"\n";
  expect_error(error_of(text), line_of(text, "[outputs]"), "outputs", "unknown key");
}

TEST(SceneReaderErrors, MisspeltMaterialKey) {
  // the typo replaces the right key: the error points at the typo, not at a missing key
  const std::string text =
      with(kScene, "young_modulus = \"210 GPa\"", "youngs_modulus = \"210 GPa\"");
  const std::string msg = error_of(text);
  expect_error(msg, line_of(text, "youngs_modulus"), "materials.steel.youngs_modulus",
               "unknown key");
  EXPECT_NE(msg.find("young_modulus'"), std::string::npos) << "no hint at the right key: " << msg;
}

TEST(SceneReaderErrors, UnknownMaterialKey) {
  // an extra, unknown key beside complete ones
  const std::string text =
      with(kScene, "poisson_ratio = 0.3", "poisson_ratio = 0.3\nyoungs_modulus = \"200 GPa\"");
  expect_error(error_of(text), line_of(text, "youngs_modulus"), "materials.steel.youngs_modulus",
               "unknown key");
}

TEST(SceneReaderErrors, MissingRequiredKey) {
  const std::string text = with(kScene, "end_time = \"5 us\"", "");
  expect_error(error_of(text), line_of(text, "[run]"), "run.end_time", "missing");
}

TEST(SceneReaderErrors, MissingRequiredTable) {
  const std::string text = with(kScene, "[run]\nend_time = \"5 us\"", "");
  const std::string msg = error_of(text);
  EXPECT_EQ(msg.rfind("bad.toml:", 0), 0u) << msg;
  EXPECT_NE(msg.find("run"), std::string::npos) << msg;
  EXPECT_NE(msg.find("missing"), std::string::npos) << msg;
}

TEST(SceneReaderErrors, WrongType) {
  const std::string text = with(kScene, "density = \"7850 kg/m^3\"", "density = true");
  expect_error(error_of(text), line_of(text, "density = true"), "materials.steel.density",
               "boolean");
}

TEST(SceneReaderErrors, WrongTypeInteger) {
  const std::string text = with(kScene, "divisions = [10, 2, 2]", "divisions = [10, 2.5, 2]");
  expect_error(error_of(text), line_of(text, "divisions"), "parts.bar.block.divisions", "integer");
}

TEST(SceneReaderErrors, MissingUnit) {
  const std::string text = with(kScene, "density = \"7850 kg/m^3\"", "density = 7850");
  const std::string msg = error_of(text);
  expect_error(msg, line_of(text, "density = 7850"), "materials.steel.density", "needs a unit");
  EXPECT_NE(msg.find("kg/m^3"), std::string::npos) << msg;  // shows the unit to write
}

TEST(SceneReaderErrors, MissingUnitInString) {
  const std::string text = with(kScene, "end_time = \"5 us\"", "end_time = \"5\"");
  expect_error(error_of(text), line_of(text, "end_time"), "run.end_time", "needs a unit");
}

TEST(SceneReaderErrors, WrongUnit) {
  const std::string text = with(kScene, "density = \"7850 kg/m^3\"", "density = \"7850 m/s\"");
  const std::string msg = error_of(text);
  expect_error(msg, line_of(text, "7850 m/s"), "materials.steel.density", "velocity");
  EXPECT_NE(msg.find("density"), std::string::npos) << msg;
}

TEST(SceneReaderErrors, UnknownUnit) {
  const std::string text = with(kScene, "end_time = \"5 us\"", "end_time = \"10 furlongs\"");
  const std::string msg = error_of(text);
  expect_error(msg, line_of(text, "furlongs"), "run.end_time", "unknown unit");
  EXPECT_NE(msg.find("furlongs"), std::string::npos) << msg;
}

TEST(SceneReaderErrors, UnknownUnitSystem) {
  const std::string text = with(kScene, "title = \"minimal\"", "units = \"cgs\"");
  expect_error(error_of(text), line_of(text, "units"), "scene.units", "unknown unit system");
}

TEST(SceneReaderErrors, DanglingMaterial) {
  const std::string text = with(kScene, "material = \"steel\"", "material = \"stel\"");
  const std::string msg = error_of(text);
  expect_error(msg, line_of(text, "\"stel\""), "parts.bar.material", "unknown material");
  EXPECT_NE(msg.find("stel'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("steel"), std::string::npos) << "known materials not listed: " << msg;
}

TEST(SceneReaderErrors, DanglingNodeSet) {
  const std::string text =
      with(kScene, "node_set = \"left\"\ntype", "node_set = \"nowhere\"\ntype");
  const std::string msg = error_of(text);
  expect_error(msg, line_of(text, "nowhere"), "boundary[0].node_set", "unknown node set");
  EXPECT_NE(msg.find("nowhere"), std::string::npos) << msg;
}

TEST(SceneReaderErrors, DanglingElementSet) {
  const std::string text = with(kScene, "element_set = \"all\"", "element_set = \"nowhere\"");
  const std::string msg = error_of(text);
  expect_error(msg, line_of(text, "nowhere"), "history[1].element_set", "unknown element set");
  EXPECT_NE(msg.find("nowhere"), std::string::npos) << msg;
}

TEST(SceneReaderErrors, DanglingPartInNodeSet) {
  const std::string text = with(kScene, "part = \"bar\"\nface", "part = \"bra\"\nface");
  expect_error(error_of(text), line_of(text, "\"bra\""), "node_sets.left.part", "unknown part");
}

TEST(SceneReaderErrors, MalformedToml) {
  const std::string text = with(kScene, "[parts.bar]", "[parts.bar");
  const std::string msg = error_of(text);
  expect_error(msg, line_of(text, "[parts.bar"), "", "malformed TOML");
}

TEST(SceneReaderErrors, BlockAndMesh) {
  const std::string text =
      with(kScene, "divisions = [10, 2, 2] }",
           "divisions = [10, 2, 2] }\nmesh = { unit = \"mm\", nodes = [], hexes = [] }");
  const std::string msg = error_of(text);
  expect_error(msg, line_of(text, "[parts.bar]"), "parts.bar", "exactly one of 'block' or 'mesh'");
}

TEST(SceneReaderErrors, NeitherBlockNorMesh) {
  const std::string text = with(kScene,
                                "block = { origin = [\"0 mm\", \"0 mm\", \"0 mm\"], size = [\"100 "
                                "mm\", \"20 mm\", \"20 mm\"], divisions = [10, 2, 2] }",
                                "");
  expect_error(error_of(text), line_of(text, "[parts.bar]"), "parts.bar", "exactly one of");
}

TEST(SceneReaderErrors, ZeroDivisions) {
  const std::string text = with(kScene, "divisions = [10, 2, 2]", "divisions = [10, 0, 2]");
  expect_error(error_of(text), line_of(text, "divisions"), "parts.bar.block.divisions", "positive");
}

TEST(SceneReaderErrors, TwoDivisions) {
  const std::string text = with(kScene, "divisions = [10, 2, 2]", "divisions = [10, 2]");
  expect_error(error_of(text), line_of(text, "divisions"), "parts.bar.block.divisions",
               "3 integers");
}

TEST(SceneReaderErrors, NegativeSize) {
  const std::string text = with(kScene, "\"100 mm\"", "\"-100 mm\"");
  expect_error(error_of(text), line_of(text, "-100 mm"), "parts.bar.block.size", "positive");
}

TEST(SceneReaderErrors, NodeSetWithoutSelector) {
  const std::string text = with(kScene, "face = \"x-\"\n", "");
  expect_error(error_of(text), line_of(text, "[node_sets.left]"), "node_sets.left",
               "exactly one of face, box, nodes");
}

TEST(SceneReaderErrors, NodeSetWithTwoSelectors) {
  const std::string text = with(kScene, "face = \"x-\"\n", "face = \"x-\"\nall = true\n");
  expect_error(error_of(text), line_of(text, "[node_sets.left]"), "node_sets.left",
               "exactly one of");
}

TEST(SceneReaderErrors, BadFace) {
  const std::string text = with(kScene, "face = \"x-\"", "face = \"w-\"");
  expect_error(error_of(text), line_of(text, "face"), "node_sets.left.face", "not a face");
}

TEST(SceneReaderErrors, PoissonHalf) {
  const std::string text = with(kScene, "poisson_ratio = 0.3", "poisson_ratio = 0.5");
  expect_error(error_of(text), line_of(text, "poisson_ratio"), "materials.steel.poisson_ratio",
               "(-1, 0.5)");
}

TEST(SceneReaderErrors, SphSubcyclesOutOfRange) {
  for (const char* v : {"0", "-2", "1001"}) {
    const std::string text = kScene + std::string("\n[sph]\nsubcycles = ") + v + "\n";
    expect_error(error_of(text), line_of(text, "subcycles"), "sph.subcycles", "1 to 1000");
  }
  const std::string text = kScene + std::string("\n[sph]\nsubcycles = 2.5\n");
  expect_error(error_of(text), line_of(text, "subcycles"), "sph.subcycles", "integer");
}

TEST(SceneReaderErrors, NonPositiveEndTime) {
  const std::string text = with(kScene, "end_time = \"5 us\"", "end_time = \"-5 us\"");
  expect_error(error_of(text), line_of(text, "end_time"), "run.end_time", "positive");
}

TEST(SceneReaderErrors, BadDofs) {
  const std::string text = with(kScene, "dofs = \"xz\"", "dofs = \"xw\"");
  expect_error(error_of(text), line_of(text, "dofs"), "boundary[0].dofs", "x, y and z");
}

TEST(SceneReaderErrors, BadHistoryComponent) {
  const std::string text = with(kScene, "components = \"xx xy\"", "components = \"xx qq\"");
  expect_error(error_of(text), line_of(text, "xx qq"), "history[1].components",
               "unknown component 'qq'");
}

TEST(SceneReaderErrors, UnknownKeyInArrayOfTables) {
  const std::string text = with(kScene, "dofs = \"xz\"", "dofs = \"xz\"\nramp = \"1 us\"");
  expect_error(error_of(text), line_of(text, "ramp ="), "boundary[0].ramp", "unknown key");
}

TEST(SceneReaderErrors, InvertedElementInMesh) {
  // each face's node order reversed: the hexahedron is mirrored (negative volume); reversing
  // all eight nodes would only rotate it
  const std::string text = with(kMeshScene, "[7, 11, 12, 13, 14, 15, 16, 17, 18]",
                                "[7, 14, 13, 12, 11, 18, 17, 16, 15]");
  const blunt::SceneSpec s = blunt::read_scene_string(text, "inverted.toml");  // reads fine
  try {
    blunt::build_scene(s);
    FAIL() << "an inverted element was accepted";
  } catch (const blunt::InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("inverted.toml"), std::string::npos) << msg;
    EXPECT_NE(msg.find("element 7"), std::string::npos) << msg;
    EXPECT_NE(msg.find("part 'cube'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("inverted"), std::string::npos) << msg;
  }
}

TEST(SceneReaderErrors, MeshRefersToUndefinedNode) {
  const std::string text = with(kMeshScene, "[7, 11, 12, 13, 14, 15, 16, 17, 18]",
                                "[7, 11, 12, 13, 14, 15, 16, 17, 99]");
  const blunt::SceneSpec s = blunt::read_scene_string(text, "dangling.toml");
  try {
    blunt::build_scene(s);
    FAIL() << "a hexahedron on an undefined node was accepted";
  } catch (const blunt::InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("dangling.toml:" + std::to_string(line_of(text, "[parts.cube]")) + ":"),
              std::string::npos)
        << msg;
    EXPECT_NE(msg.find("node 99"), std::string::npos) << msg;
    EXPECT_NE(msg.find("element 7"), std::string::npos) << msg;
  }
}

TEST(SceneReaderErrors, MeshWithoutUnit) {
  const std::string text = with(kMeshScene, "unit = \"mm\"\n", "");
  expect_error(error_of(text), line_of(text, "[parts.cube.mesh]"), "parts.cube.mesh.unit",
               "missing");
}

TEST(SceneReaderErrors, MissingFile) {
  const fs::path path = fs::temp_directory_path() / "blunt_no_such_dir_7f3a" / "nothere.toml";
  ASSERT_FALSE(fs::exists(path));
  try {
    blunt::read_scene_file(path.string());
    FAIL() << "a missing file was read";
  } catch (const blunt::InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find("cannot open"), std::string::npos) << msg;
  }
}

TEST(SceneReaderErrors, DirectoryIsNotAScene) {
  // a directory opens as a stream on Linux but reads as empty text
  const std::string dir = fs::temp_directory_path().string();
  try {
    blunt::read_scene_file(dir);
    FAIL() << "a directory was read as a scene";
  } catch (const blunt::InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(dir + ":", 0), 0u) << msg;
    EXPECT_NE(msg.find("directory"), std::string::npos) << msg;
  }
}

TEST(SceneReaderErrors, FileErrorsNameThePath) {
  const fs::path dir =
      fs::temp_directory_path() /
      ("blunt_reader_" +
       std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
  fs::create_directories(dir);
  const fs::path file = dir / "typo.toml";
  const std::string text = with(kScene, "material = \"steel\"", "material = \"stel\"");
  {
    std::ofstream out(file);
    out << text;
  }
  std::string msg;
  try {
    blunt::read_scene_file(file.string());
  } catch (const blunt::InputError& e) {
    msg = e.what();
  }
  fs::remove_all(dir);
  expect_error(msg, line_of(text, "\"stel\""), "parts.bar.material", "unknown material",
               file.string());
}

}  // namespace

// Graded blocks: first_cell with growth and grade_from; bad combinations name the key.
TEST(SceneReaderErrors, GradedBlockKeys) {
  const std::string block = R"(divisions = [10, 2, 2] })";
  const std::string graded = R"(first_cell = ["2 mm", "5 mm", "5 mm"], growth = 1.3, grade_from = ["max", "min", "min"] })";
  ASSERT_NE(kScene.find(block), std::string::npos);
  const std::string ok = with(kScene, block, graded);
  const blunt::SceneSpec spec = blunt::read_scene_string(ok, "graded.toml");
  ASSERT_TRUE(spec.parts[0].block.has_value());
  EXPECT_TRUE(spec.parts[0].block->from_max[0]);
  EXPECT_EQ(spec.parts[0].block->growth, 1.3);
  const std::string both = with(kScene, block, R"(divisions = [10, 2, 2], first_cell = ["2 mm", "5 mm", "5 mm"] })");
  expect_error(error_of(both), line_of(both, "first_cell"), "divisions", "either");
  const std::string growth = with(ok, "growth = 1.3", "growth = 3.0");
  expect_error(error_of(growth), line_of(growth, "growth"), "growth", "[1, 2]");
  const std::string end = with(ok, R"("max", "min", "min")", R"("top", "min", "min")");
  expect_error(error_of(end), line_of(end, "grade_from"), "grade_from", "top");
}
