// (c) --set overrides: each line of the input is one KEY=VALUE, applied to a small valid scene that has every kind
// of table (sphere, sphere file, wall with motion, fill), so that overrides reach every reader.
#include "fuzz_common.hpp"

namespace {
const char* kScene = R"([simulation]
duration = 0.01
seed = 7

[output]
every = 0.001

[[material]]
name = "stone"
density = 2650.0
youngs_modulus = 5.0e7
poisson_ratio = 0.25

[[material]]
name = "steel"
density = 7800.0
youngs_modulus = 2.0e8
poisson_ratio = 0.3

[[interaction]]
materials = ["stone", "stone"]
model = "hertz_mindlin"
restitution = 0.5
friction = 0.5

[[interaction]]
materials = ["stone", "steel"]
model = "linear"
normal_stiffness = 1.0e5
restitution = 0.6
friction = 0.4

[[sphere]]
material = "stone"
radius = 0.005
position = [0.0, 0.0, 0.01]

[[spheres_from_file]]
path = "spheres.txt"
material = "stone"
radius = 0.002

[[wall]]
name = "floor"
kind = "plane"
material = "steel"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]

[[wall.motion]]
type = "vibration"
amplitude = 0.001
frequency = 10.0

[[fill]]
region = "box"
min = [0.1, 0.0, 0.0]
max = [0.2, 0.1, 0.1]
count = 10
material = "stone"
radius = { distribution = "uniform", min = 0.002, max = 0.004 }
)";
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string scene = [] {
    fuzz::write("spheres.txt", "0.05 0 0.01 0.002\n0.06 0 0.01\n");
    return fuzz::write("scene.toml", kScene);
  }();
  std::vector<std::string> overrides;
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  // One override per line; a final newline ends the last line rather than adding an empty override.
  for (std::size_t start = 0; start < in.size() && overrides.size() < 16;) {
    const std::size_t end = std::min(in.find('\n', start), in.size());
    overrides.emplace_back(in.substr(start, end - start));
    start = end + 1;
  }
  if (in.empty()) overrides.emplace_back();
  fuzz::load(scene, overrides, scene);
  return 0;
}
