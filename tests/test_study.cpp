// Study files of `pavedem sweep` (io/study.hpp): the grid's order and case names, explicit cases, and the scene hash
// that tells a run done before from one to do. The sweep itself runs on Dask: tests/py/test_sweep.py.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "pavedem/io/study.hpp"
#include "util.hpp"

namespace pavedem {

namespace fs = std::filesystem;
namespace {

const std::string kStudies = std::string(PAVEDEM_SOURCE_DIR) + "/tests/data/studies/";
const std::string kScene = std::string(PAVEDEM_SOURCE_DIR) + "/tests/data/scenes/sweep_specimen.toml";

TEST(Study, TheGridIsEveryCombinationWithTheLastKeyChangingFastest) {
  const io::Study s = io::read_study(kStudies + "sweep_grid.toml");
  EXPECT_EQ(s.replicates, 1);
  EXPECT_EQ(s.keys, (std::vector<std::string>{"gyratory.speed_up", "gyratory.pressure"}));
  ASSERT_EQ(s.cases.size(), 4u);
  const std::vector<std::vector<std::string>> want = {{"gyratory.speed_up=12", "gyratory.pressure=400000.0"},
                                                      {"gyratory.speed_up=12", "gyratory.pressure=600000.0"},
                                                      {"gyratory.speed_up=16", "gyratory.pressure=400000.0"},
                                                      {"gyratory.speed_up=16", "gyratory.pressure=600000.0"}};
  for (std::size_t c = 0; c < 4; ++c) {
    EXPECT_EQ(s.cases[c].id, "c00" + std::to_string(c + 1));
    EXPECT_EQ(s.cases[c].overrides(), want[c]);
  }
  // The table's values: the integer and the number as TOML read them.
  EXPECT_TRUE(s.cases[0].values[0].is_number_integer());
  EXPECT_EQ(s.cases[0].values[0].get<int>(), 12);
  EXPECT_EQ(s.cases[1].values[1].get<double>(), 6e5);
  EXPECT_EQ(s.scene, kScene);
}

TEST(Study, ExplicitCasesTakeDottedAndQuotedKeysAlike) {
  const io::Study s = io::read_study(kStudies + "sweep_cases.toml");
  EXPECT_EQ(s.keys, (std::vector<std::string>{"gyratory.speed_up", "gyratory.pressure"}));
  ASSERT_EQ(s.cases.size(), 2u);
  EXPECT_EQ(s.cases[0].overrides(), (std::vector<std::string>{"gyratory.speed_up=16"}));
  EXPECT_TRUE(s.cases[0].values[1].is_null());  // the first case leaves the pressure as the scene has it
  EXPECT_EQ(s.cases[1].overrides(), (std::vector<std::string>{"gyratory.speed_up=12", "gyratory.pressure=500000.0"}));
}

TEST(Study, TheSceneHashIsOfTheSceneAsReadNotOfItsLayout) {
  const std::string text = test::scene_text("sweep_specimen");
  const std::string h = io::scene_hash(text, kScene, {"gyratory.speed_up=16", "simulation.seed=1"});
  EXPECT_EQ(h.size(), 16u);
  // The same scene written otherwise (a comment, spacing, the key in another table form) has the same hash, and an
  // override gives the same hash as the file saying so.
  const std::string other = test::scene_text(
      "sweep_specimen", {{"speed_up = 12\n", "speed_up   =   16   # faster\n"}, {"seed = 1\n", "seed = 1 # one\n"}});
  EXPECT_EQ(io::scene_hash(other, kScene, {}), h);
  EXPECT_EQ(io::scene_hash(text, kScene, {"simulation.seed=1", "gyratory.speed_up=16"}), h);
  // Another value or seed is another run.
  EXPECT_NE(io::scene_hash(text, kScene, {"gyratory.speed_up=16", "simulation.seed=2"}), h);
  EXPECT_NE(io::scene_hash(text, kScene, {"gyratory.speed_up=16.5", "simulation.seed=1"}), h);
  EXPECT_NE(io::scene_hash(text, kScene, {"gyratory.speed_up=16", "simulation.seed=1", "output.every=0.02"}), h);
}

TEST(Study, AFileTheSceneNamesIsInTheHashByItsContents) {
  // A scene reading a sphere file (relative to the scene's folder): editing the file is another run; moving the
  // scene and its file elsewhere, or rewriting the file with the same bytes, is not.
  const fs::path dir = test::fresh_test_folder("pavedem_study_hash");
  const std::string scene =
      "[simulation]\nduration = 0.01\n[[material]]\nname = \"glass\"\ndensity = 2500\n"
      "youngs_modulus = 1e8\npoisson_ratio = 0.25\n[[interaction]]\nmaterials = [\"glass\", "
      "\"glass\"]\nmodel = \"linear\"\nnormal_stiffness = 1e4\nrestitution = 0.5\n"
      "[[spheres_from_file]]\npath = \"beads.xyz\"\nmaterial = \"glass\"\nradius = 0.001\n";
  const std::string path = test::write_file(dir, "scene.toml", scene);
  test::write_file(dir, "beads.xyz", "0 0 0.01\n0 0 0.02\n");
  const std::string h = io::scene_hash(scene, path, {});
  EXPECT_EQ(io::scene_hash(scene, path, {}), h);
  test::write_file(dir, "beads.xyz", "0 0 0.01\n0 0 0.02\n");
  EXPECT_EQ(io::scene_hash(scene, path, {}), h);
  const std::string moved = test::write_file(dir / "elsewhere", "scene.toml", scene);
  test::write_file(dir / "elsewhere", "beads.xyz", "0 0 0.01\n0 0 0.02\n");
  EXPECT_EQ(io::scene_hash(scene, moved, {}), h);
  test::write_file(dir, "beads.xyz", "0 0 0.01\n0 0 0.03\n");
  EXPECT_NE(io::scene_hash(scene, path, {}), h);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace pavedem
