// Spheres on the wrong side of a wall are refused before the run starts, naming the table and its line.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "pavedem/io/scene.hpp"
#include "util.hpp"

namespace {

std::string write(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "pavedem_scene_walls";
  std::filesystem::create_directories(dir);
  const auto path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

// A floor and a mould (tests/data/scenes/), and the same with one sphere of radius 4 mm at `position`, written to
// `name`.
const std::string kBase = pavedem::test::scene_text("mould_on_a_floor_without_particles");

std::string with_sphere(const std::string& name, const std::string& position) {
  return write(name, kBase + "[[sphere]]\nmaterial = \"m\"\nradius = 0.004\nposition = " + position + "\n");
}

std::string load_error(const std::string& path) {
  try {
    pavedem::io::load_scene(path);
  } catch (const pavedem::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(SceneWalls, SphereBehindAPlaneIsRefused) {
  const std::string path = with_sphere("behind.toml", "[0, 0, -0.01]");
  const std::string msg = load_error(path);
  const auto header_line = std::count(kBase.begin(), kBase.end(), '\n') + 1;
  EXPECT_NE(msg.find("behind.toml:" + std::to_string(header_line) + ": key 'sphere[0]'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("behind plane wall \"floor\""), std::string::npos) << msg;
}

TEST(SceneWalls, SphereOutsideTheMouldIsRefusedButAboveItIsFine) {
  const std::string outside = with_sphere("outside.toml", "[0.08, 0, 0.02]");
  EXPECT_NE(load_error(outside).find("outside cylinder wall \"mould\""), std::string::npos) << load_error(outside);
  const std::string above = with_sphere("above.toml", "[0.0, 0, 0.2]");
  EXPECT_EQ(load_error(above), "");
  // Just touching the floor and the mould from inside is allowed (an initial overlap, not the wrong side).
  const std::string touching = with_sphere("touching.toml", "[0.047, 0, 0.003]");
  EXPECT_EQ(load_error(touching), "");
}
