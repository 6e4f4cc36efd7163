// Spheres on the wrong side of a wall are refused before the run starts (issue 4), naming the table and its line.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "pavedem/io/scene.hpp"

namespace {

std::string write(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "pavedem_scene_walls";
  std::filesystem::create_directories(dir);
  const auto path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

const char* kBase = R"([simulation]
duration = 0.01
[[material]]
name = "m"
density = 2500
youngs_modulus = 1e7
poisson_ratio = 0.25
[[interaction]]
materials = ["m", "m"]
model = "linear"
normal_stiffness = 1e4
restitution = 0.5
friction = 0.5
[[wall]]
name = "floor"
kind = "plane"
material = "m"
point = [0, 0, 0]
normal = [0, 0, 1]
[[wall]]
name = "mould"
kind = "cylinder"
material = "m"
point = [0, 0, 0]
radius = 0.05
height = 0.1
)";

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
  const std::string path = write("behind.toml", std::string(kBase) + R"([[sphere]]
material = "m"
radius = 0.004
position = [0, 0, -0.01]
)");
  const std::string msg = load_error(path);
  const auto header_line = std::count(kBase, kBase + std::char_traits<char>::length(kBase), '\n') + 1;
  EXPECT_NE(msg.find("behind.toml:" + std::to_string(header_line) + ": key 'sphere[0]'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("behind plane wall \"floor\""), std::string::npos) << msg;
}

TEST(SceneWalls, SphereOutsideTheMouldIsRefusedButAboveItIsFine) {
  const std::string outside = write("outside.toml", std::string(kBase) + R"([[sphere]]
material = "m"
radius = 0.004
position = [0.08, 0, 0.02]
)");
  EXPECT_NE(load_error(outside).find("outside cylinder wall \"mould\""), std::string::npos) << load_error(outside);
  const std::string above = write("above.toml", std::string(kBase) + R"([[sphere]]
material = "m"
radius = 0.004
position = [0.0, 0, 0.2]
)");
  EXPECT_EQ(load_error(above), "");
  // Just touching the floor and the mould from inside is allowed (an initial overlap, not the wrong side).
  const std::string touching = write("touching.toml", std::string(kBase) + R"([[sphere]]
material = "m"
radius = 0.004
position = [0.047, 0, 0.003]
)");
  EXPECT_EQ(load_error(touching), "");
}
