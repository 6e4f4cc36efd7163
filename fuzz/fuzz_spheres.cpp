// (b) A sphere file: a fixed valid scene reads the input through [[spheres_from_file]] (with a `radius` key, so
// that both three- and four-column lines are valid).
#include "fuzz_common.hpp"

namespace {
const char* kScene = R"([simulation]
duration = 0.01

[[material]]
name = "stone"
density = 2650.0
youngs_modulus = 5.0e7
poisson_ratio = 0.25

[[interaction]]
materials = ["stone", "stone"]
model = "hertz_mindlin"
restitution = 0.5
friction = 0.5

[[spheres_from_file]]
path = "spheres.txt"
material = "stone"
radius = 0.002
)";
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string scene = fuzz::write("scene.toml", kScene);
  fuzz::write("spheres.txt", {reinterpret_cast<const char*>(data), size});
  // Errors name the sphere file (bad lines) or the scene (no particles): both lie in the fuzzer's folder.
  fuzz::load(scene, {}, fuzz::dir().string());
  return 0;
}
