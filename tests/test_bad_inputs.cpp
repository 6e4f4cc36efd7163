// The corpus of bad inputs (tests/data/bad_inputs/, docs/fuzzing.md): every input that once crashed, hung or
// slipped through the readers, found by the fuzzers in fuzz/ or written by hand, must now be refused quickly with the
// InputError it states, never with another exception.
//   *.toml    scene files, loaded as they are;
//   *.xyz     sphere files, read through a [[spheres_from_file]] of a small valid scene (with a `radius` key);
//   *.set     --set overrides, one per line, each applied alone to a small valid scene;
//   loads/    scenes that once reached undefined behaviour and are valid: they must load.
// Each file states what it must produce in lines "# expect: WHERE: MESSAGE" at its top (in a .set file, before each
// override): WHERE is the line the error names (in the file itself, or for a .set file in the scene it is applied
// to), `--set` for an error that names the override, or `set` for an error in the value an override gave its key
// (which names the override instead of a line); MESSAGE is the key and the reason, "..." standing for any
// text (a computed number, a path). Every stated error must be among those reported. Files that cannot hold a comment
// (empty or binary ones) have their expectations in kUnwritable below. loads/ files state "# expect: loads, N
// particles".
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <ctime>
#include <typeinfo>
#include <vector>

#include "pavedem/io/scene.hpp"
#include "util.hpp"

namespace {

namespace fs = std::filesystem;
using pavedem::InputError;
using pavedem::io::load_scene;
using pavedem::test::reports;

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

// A small valid scene without particles: the stone and steel parts of tests/data/scenes/parts/.
const std::string kHead = "[simulation]\nduration = 0.01\nseed = 7\n" + pavedem::test::scene_text("parts/stone") +
                          pavedem::test::scene_text("parts/steel");

/// The scene the overrides of *.set files are applied to: one table of every kind, as in fuzz/fuzz_set.cpp.
const std::string kOverrideScene =
    kHead +
    pavedem::test::scene_text("parts/moving_stone_sphere",
                              {{"velocity = [0.1, 0.0, -0.2]\n", ""}, {"angular_velocity = [0.0, 3.0, 0.0]\n", ""}}) +
    pavedem::test::scene_text("parts/steel_floor") + R"(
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

// Expectations of the files that cannot hold them: the empty file and those with NUL or other binary bytes.
const std::map<std::string, std::vector<std::string>> kUnwritable = {
    {"empty.toml", {"1: key 'simulation': missing [simulation] table", "1: key 'simulation.duration': missing"}},
    {"binary_garbage.toml", {"1: Encountered invalid utf-8 sequence"}},
    {"nul_byte.toml", {"2: Error while parsing floating-point: expected decimal digit, saw '\\u0000'"}},
    {"toml_header_control_char.toml",
     {"1: Error while parsing key: expected bare key starting character or string delimiter, saw '\\u0002'"}},
    {"spheres_binary_garbage.xyz", {"1: a value is not a finite number", "2: a value is not a finite number"}},
    {"spheres_nul_bytes.xyz", {"1: a value is not a finite number"}},
};

const std::string kExpect = "# expect: ";

/// The expectations of a .toml or .xyz file of the corpus: its leading "# expect: " lines, or its kUnwritable entry.
std::vector<std::string> expectations_of(const fs::path& p) {
  if (const auto it = kUnwritable.find(p.filename().string()); it != kUnwritable.end()) return it->second;
  std::vector<std::string> out;
  std::ifstream in(p, std::ios::binary);
  for (std::string line; std::getline(in, line) && line.rfind(kExpect, 0) == 0;)
    out.push_back(line.substr(kExpect.size()));
  return out;
}

/// The overrides of a .set file, each with the expectations on the lines before it.
std::vector<std::pair<std::string, std::vector<std::string>>> overrides_of(const fs::path& p) {
  std::vector<std::pair<std::string, std::vector<std::string>>> out;
  std::vector<std::string> pending;
  std::ifstream in(p, std::ios::binary);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(kExpect, 0) == 0) {
      pending.push_back(line.substr(kExpect.size()));
    } else {
      out.emplace_back(line, pending);
      pending.clear();
    }
  }
  if (!pending.empty()) out.emplace_back("(end of file)", pending);  // an expectation with no override: fails below
  return out;
}

class BadInputs : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = pavedem::test::fresh_test_folder("pavedem_bad"); }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string write(const std::string& name, const std::string& text) {
    return pavedem::test::write_file(dir_, name, text);
  }

  /// Loads `scene` (with `overrides`) and returns the InputError's message; any other outcome fails the test
  /// (labelled `what`). The load must take less than kSeconds of CPU time.
  std::string refuse(const std::string& what, const std::string& scene,
                     const std::vector<std::string>& overrides = {}) {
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

TEST(BadInputsMatcher, MatchesLineKeyAndReasonInOrder) {
  const std::string msg = "a.toml:3: key 'x.y': expected a number > 0, got inf\na.toml:9: key 'z': unknown key";
  EXPECT_TRUE(reports(msg, "a.toml:", "3: key 'x.y': expected a number > 0, got inf"));
  EXPECT_TRUE(reports(msg, "a.toml:", "3: key 'x.y': expected ... got inf"));
  EXPECT_TRUE(reports(msg, "a.toml:", "9: key 'z': unknown"));
  EXPECT_FALSE(reports(msg, "a.toml:", "4: key 'x.y': expected"));         // another line
  EXPECT_FALSE(reports(msg, "b.toml:", "3: key 'x.y': expected"));         // another file
  EXPECT_FALSE(reports(msg, "a.toml:", "3: key 'x': expected"));           // another key
  EXPECT_FALSE(reports(msg, "a.toml:", "3: key 'x.y': ... got nan"));      // another reason
  EXPECT_FALSE(reports(msg, "a.toml:", "3: key 'x.y': got ... number"));   // out of order
  EXPECT_FALSE(reports(msg, "a.toml:", "3: key 'x.y': ... unknown key"));  // across two errors
}

TEST_F(BadInputs, CorpusIsThere) {
  ASSERT_TRUE(fs::is_directory(kCorpus)) << kCorpus;
  EXPECT_GE(corpus(".toml").size(), 20u);
  EXPECT_GE(corpus(".xyz").size(), 5u);
  EXPECT_GE(corpus(".set").size(), 3u);
  // Nothing in the corpus goes unread, and every entry of kUnwritable is a file there.
  for (const auto& e : fs::directory_iterator(kCorpus)) {
    const std::string ext = e.path().extension().string();
    EXPECT_TRUE(e.is_directory() ? e.path().filename() == "loads" : ext == ".toml" || ext == ".xyz" || ext == ".set")
        << e.path().filename() << " is not read by this test";
  }
  for (const auto& [name, expected] : kUnwritable) EXPECT_TRUE(fs::is_regular_file(kCorpus / name)) << name;
}

TEST_F(BadInputs, ScenesAreRefusedWithTheirStatedErrors) {
  for (const fs::path& p : corpus(".toml")) {
    const std::string file = p.string();
    const auto expected = expectations_of(p);
    EXPECT_FALSE(expected.empty()) << p.filename() << ": states no \"" << kExpect << "LINE: MESSAGE\"";
    const std::string msg = refuse(p.filename().string(), file);
    for (const std::string& e : expected)
      EXPECT_TRUE(reports(msg, file + ":", e)) << p.filename() << ": expected\n  " << file << ":" << e << "\nin\n"
                                               << msg;
  }
}

// One problem is reported once: where a key's value is wrong, or a table is not a table, or two exclusive sets of
// keys are given, the reader says so and does not also report the keys that this makes "missing". These files state
// every error they must produce, no more.
TEST_F(BadInputs, ScenesWhoseStatedErrorsAreAllTheirErrors) {
  for (const char* name :
       {"simulation_array_of_tables.toml", "wall_and_motion_inf.toml", "burgers_micro_and_macro.toml"}) {
    const fs::path p = kCorpus / name;
    const std::string file = p.string();
    const std::string msg = refuse(name, file);
    std::size_t errors = 0;
    std::istringstream lines(msg);
    for (std::string line; std::getline(lines, line);)
      if (line.find(file + ":") != std::string::npos) ++errors;
    EXPECT_EQ(errors, expectations_of(p).size()) << name << ":\n" << msg;
  }
}

TEST_F(BadInputs, SphereFilesAreRefusedWithTheirStatedErrors) {
  for (const fs::path& p : corpus(".xyz")) {
    const auto expected = expectations_of(p);
    EXPECT_FALSE(expected.empty()) << p.filename() << ": states no \"" << kExpect << "LINE: MESSAGE\"";
    const std::string scene = write("scene.toml", sphere_file_scene(p));
    const std::string msg = refuse(p.filename().string(), scene);
    const std::string file = p.generic_string();
    for (const std::string& e : expected)
      EXPECT_TRUE(reports(msg, file + ":", e)) << p.filename() << ": expected\n  " << file << ":" << e << "\nin\n"
                                               << msg;
  }
}

TEST_F(BadInputs, OverridesAreRefusedWithTheirStatedErrors) {
  const std::string scene = write("scene.toml", kOverrideScene);
  for (const fs::path& p : corpus(".set")) {
    int n = 0;
    for (const auto& [line, expected] : overrides_of(p)) {
      const std::string what = fmt::format("{} override {}: --set '{}'", p.filename().string(), ++n, line);
      EXPECT_FALSE(expected.empty()) << what << ": states no \"" << kExpect << "WHERE: MESSAGE\" before it";
      const std::string msg = refuse(what, scene, {line});
      for (const std::string& e : expected) {
        // "--set: MESSAGE" names the override itself, "set: MESSAGE" an error in the value it gave a key (named by
        // the override, not by a line), "LINE: MESSAGE" a line of the scene.
        const bool on_override = e.rfind("--set: ", 0) == 0, on_value = e.rfind("set: ", 0) == 0;
        const std::string prefix = on_override ? scene + ": --set '" + line + "': "
                                   : on_value  ? scene + ": --set " + line + ": "
                                               : scene + ":";
        const std::string pattern = on_override ? e.substr(7) : on_value ? e.substr(5) : e;
        EXPECT_TRUE(reports(msg, prefix, pattern)) << what << ": expected\n  " << prefix << pattern << "\nin\n" << msg;
      }
    }
  }
}

TEST_F(BadInputs, OnceUndefinedNowLoad) {
  for (const auto& e : fs::directory_iterator(kCorpus / "loads")) {
    EXPECT_EQ(e.path().extension(), ".toml") << e.path().filename() << " is not read by this test";
    if (e.path().extension() != ".toml") continue;
    const auto expected = expectations_of(e.path());
    std::size_t count = 0;
    const bool stated = expected.size() == 1 && std::sscanf(expected[0].c_str(), "loads, %zu particle", &count) == 1;
    EXPECT_TRUE(stated) << e.path().filename() << ": states no \"" << kExpect << "loads, N particles\"";
    const double t0 = cpu_seconds();
    try {
      const auto s = load_scene(e.path().string());
      EXPECT_EQ(s.world.particles.size(), count) << e.path().filename();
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
  EXPECT_NE(
      refuse("--set VALUE with a key of 100001 parts", scene, {"simulation.duration={ " + key + " = 1 }"}).find(scene),
      std::string::npos);
}

TEST_F(BadInputs, ValuesNestedThousandsDeep) {
  // toml++ stops at 256 levels of arrays or inline tables.
  const std::string arrays =
      write("arrays.toml", "a = " + std::string(100'000, '[') + std::string(100'000, ']') + "\n");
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
