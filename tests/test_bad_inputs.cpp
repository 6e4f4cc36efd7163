// The corpus of bad inputs (tests/data/bad_inputs/, docs/fuzzing.md): every input that once crashed, hung or
// slipped through the readers, found by the fuzzers in fuzz/ or written by hand, must now be refused quickly with an
// InputError naming the file (and the line, where the input has lines), never with another exception.
//   *.toml    scene files, loaded as they are;
//   *.xyz     sphere files, read through a [[spheres_from_file]] of a small valid scene (with a `radius` key);
//   *.set     --set overrides, one per line, each applied alone to a small valid scene;
//   loads/    scenes that once reached undefined behaviour and are valid: they must load.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <functional>
#include <regex>
#include <sstream>
#include <string>
#include <ctime>
#include <typeinfo>
#include <vector>

#include "pavedem/io/scene.hpp"

namespace {

namespace fs = std::filesystem;
using pavedem::InputError;
using pavedem::io::load_scene;

const fs::path kCorpus = fs::path(PAVEDEM_SOURCE_DIR) / "tests" / "data" / "bad_inputs";
// Each input must be refused well within this much CPU time (they take milliseconds; the million bad lines a quarter
// of a second): a guard against quadratic or runaway parsing, not a speed target. It is the thread's CPU time, not
// the wall clock, so that a machine busy with other work (a parallel ctest, a benchmark) does not fail it.
constexpr double kSeconds = 1.0;

/// CPU time of the calling thread, s.
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

const std::string kHead = R"([simulation]
duration = 0.01
seed = 7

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
)";

/// The scene the overrides of *.set files are applied to: one table of every kind, as in fuzz/fuzz_set.cpp.
const std::string kOverrideScene = kHead + R"(
[[sphere]]
material = "stone"
radius = 0.005
position = [0.0, 0.0, 0.01]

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

std::string sphere_file_scene(const fs::path& data) {
  return kHead + fmt::format("\n[[spheres_from_file]]\npath = \"{}\"\nmaterial = \"stone\"\nradius = 0.002\n",
                             data.generic_string());
}

std::vector<fs::path> corpus(const std::string& ext) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(kCorpus))
    if (e.is_regular_file() && e.path().extension() == ext) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

class BadInputs : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / fmt::format("pavedem_bad_{}_{}", ::getpid(), info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }

  /// Loads `scene` (with `overrides`) and returns the InputError's message; any other outcome fails the test
  /// (labelled `what`). The load must take less than kSeconds of CPU time.
  std::string refuse(const std::string& what, const std::string& scene, const std::vector<std::string>& overrides = {}) {
    const double t0 = cpu_seconds();
    std::string msg;
    try {
      load_scene(scene, overrides);
      ADD_FAILURE() << what << ": loaded, but an InputError was expected";
    } catch (const InputError& e) {
      msg = e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << what << ": " << typeid(e).name() << " instead of an InputError: " << e.what();
    } catch (...) {
      ADD_FAILURE() << what << ": a non-standard exception instead of an InputError";
    }
    const double s = cpu_seconds() - t0;
    EXPECT_LT(s, kSeconds) << what << ": took " << s << " s of CPU time";
    return msg;
  }

  fs::path dir_;
};

/// `msg` names `file` followed by a line number ("FILE:LINE:").
bool names_line(const std::string& msg, const std::string& file) {
  for (std::size_t at = msg.find(file + ":"); at != std::string::npos; at = msg.find(file + ":", at + 1)) {
    const std::size_t d = at + file.size() + 1;
    if (d < msg.size() && std::isdigit(static_cast<unsigned char>(msg[d]))) return true;
  }
  return false;
}

TEST_F(BadInputs, CorpusIsThere) {
  ASSERT_TRUE(fs::is_directory(kCorpus)) << kCorpus;
  EXPECT_GE(corpus(".toml").size(), 20u);
  EXPECT_GE(corpus(".xyz").size(), 5u);
  EXPECT_GE(corpus(".set").size(), 3u);
}

TEST_F(BadInputs, ScenesAreRefusedWithFileAndLine) {
  for (const fs::path& p : corpus(".toml")) {
    const std::string file = p.string();
    const std::string msg = refuse(p.filename().string(), file);
    EXPECT_TRUE(names_line(msg, file)) << p.filename() << ": the error names no FILE:LINE:\n" << msg;
  }
}

TEST_F(BadInputs, SphereFilesAreRefusedWithFileAndLine) {
  for (const fs::path& p : corpus(".xyz")) {
    const std::string scene = write("scene.toml", sphere_file_scene(p));
    const std::string msg = refuse(p.filename().string(), scene);
    EXPECT_TRUE(names_line(msg, p.generic_string())) << p.filename() << ": the error names no FILE:LINE:\n" << msg;
  }
}

TEST_F(BadInputs, OverridesAreRefusedNamingTheScene) {
  const std::string scene = write("scene.toml", kOverrideScene);
  for (const fs::path& p : corpus(".set")) {
    std::ifstream in(p, std::ios::binary);
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
      const std::string what = fmt::format("{}:{}: --set '{}'", p.filename().string(), n, line);
      const std::string msg = refuse(what, scene, {line});
      EXPECT_NE(msg.find(scene), std::string::npos) << what << ": the error does not name the scene:\n" << msg;
    }
  }
}

TEST_F(BadInputs, OnceUndefinedNowLoad) {
  for (const auto& e : fs::directory_iterator(kCorpus / "loads")) {
    if (e.path().extension() != ".toml") continue;
    const double t0 = cpu_seconds();
    try {
      const auto s = load_scene(e.path().string());
      EXPECT_GT(s.world.particles.size(), 0u) << e.path().filename();
      for (std::size_t i = 0; i < s.world.particles.size(); ++i)
        EXPECT_TRUE(s.world.particles.x[i].allFinite()) << e.path().filename() << " particle " << i;
    } catch (const std::exception& ex) {
      ADD_FAILURE() << e.path().filename() << ": " << ex.what();
    }
    EXPECT_LT(cpu_seconds() - t0, kSeconds) << e.path().filename();
  }
}

// Inputs too large to keep as files, made here.

TEST_F(BadInputs, SphereFileOfAMillionBadLines) {
  std::string text;
  text.reserve(2'000'000);
  for (int k = 0; k < 1'000'000; ++k) text += "x\n";
  const std::string data = write("million.xyz", text);
  const std::string msg = refuse("a million bad lines", write("scene.toml", sphere_file_scene(data)));
  EXPECT_NE(msg.find(data + ":1: a value is not a finite number"), std::string::npos) << msg.substr(0, 500);
  EXPECT_NE(msg.find(data + ": 1000000 bad lines in all"), std::string::npos) << msg.substr(0, 500);
  EXPECT_LT(msg.size(), 5000u);  // the first ten lines, then a count
}

TEST_F(BadInputs, KeysOfTensOfThousandsOfParts) {
  // toml++ recursed once per part and overflowed the stack near 50000 parts (a segmentation fault).
  std::string key = "a";
  for (int k = 0; k < 100'000; ++k) key += ".a";
  const std::string dotted = write("dotted.toml", kHead + key + " = 1\n");
  EXPECT_TRUE(names_line(refuse("a dotted key of 100001 parts", dotted), dotted));
  const std::string header = write("header.toml", kHead + "[" + key + "]\n");
  EXPECT_TRUE(names_line(refuse("a table header of 100001 parts", header), header));
  const std::string scene = write("scene.toml", kOverrideScene);
  EXPECT_NE(refuse("--set KEY of 100001 parts", scene, {key + "=1"}).find(scene), std::string::npos);
  EXPECT_NE(refuse("--set VALUE with a key of 100001 parts", scene, {"simulation.duration={ " + key + " = 1 }"})
                .find(scene),
            std::string::npos);
}

TEST_F(BadInputs, ValuesNestedThousandsDeep) {
  // toml++ stops at 256 levels of arrays or inline tables.
  const std::string arrays = write("arrays.toml", "a = " + std::string(100'000, '[') + std::string(100'000, ']') + "\n");
  EXPECT_TRUE(names_line(refuse("arrays 100000 deep", arrays), arrays));
  std::string inl = "a = ";
  for (int k = 0; k < 100'000; ++k) inl += "{ b = ";
  inl += "1";
  for (int k = 0; k < 100'000; ++k) inl += " }";
  const std::string tables = write("tables.toml", inl + "\n");
  EXPECT_TRUE(names_line(refuse("inline tables 100000 deep", tables), tables));
}

TEST_F(BadInputs, ScenePathThatIsAFolder) {
  const std::string msg = refuse("a folder", dir_.string());
  EXPECT_NE(msg.find(dir_.string()), std::string::npos) << msg;
}

}  // namespace
