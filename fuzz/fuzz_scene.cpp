// (a) Scene text: the input is written as a scene file and loaded. A valid sphere file `spheres.txt` lies next to
// it, so that a [[spheres_from_file]] the fuzzer writes can load.
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool once = [] {
    fuzz::write("spheres.txt", "0 0 0.01 0.002\n0.01 0 0.01\n");
    return true;
  }();
  (void)once;
  const std::string path = fuzz::write("scene.toml", {reinterpret_cast<const char*>(data), size});
  fuzz::load(path, {}, path);
  return 0;
}
