// Shared by the fuzz targets: a private temporary folder, and the one rule every input must obey — load_scene()
// returns a usable scene or throws an InputError that names the file; anything else (another exception, a
// sanitizer report, a crash, a hang) is a bug and aborts so that libFuzzer records the input.
#pragma once

#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <typeinfo>
#include <vector>

#include "pavedem/core/types.hpp"
#include "pavedem/io/scene.hpp"

namespace fuzz {

namespace fs = std::filesystem;

/// A folder of this process, removed at exit.
inline const fs::path& dir() {
  struct Dir {
    fs::path p;
    Dir() {
      p = fs::temp_directory_path() / fmt::format("pavedem_fuzz_{}", ::getpid());
      fs::create_directories(p);
    }
    ~Dir() {
      std::error_code ec;
      fs::remove_all(p, ec);
    }
  };
  static const Dir d;
  return d.p;
}

inline std::string write(const std::string& name, std::string_view text) {
  const fs::path p = dir() / name;
  std::ofstream(p, std::ios::binary | std::ios::trunc).write(text.data(), static_cast<std::streamsize>(text.size()));
  return p.string();
}

[[noreturn]] inline void fail(const std::string& what, const std::string& detail) {
  std::fprintf(stderr, "\n==== pavedem fuzz: %s\n%s\n====\n", what.c_str(), detail.c_str());
  std::abort();
}

inline bool finite_positive(double v) { return std::isfinite(v) && v > 0.0; }

/// What a scene that loaded must satisfy for the engine to run it: finite, positive sizes and steps.
inline void check_scene(const pavedem::io::Scene& s) {
  using pavedem::Vec3;
  auto finite3 = [](const Vec3& v) { return v.allFinite(); };
  if (!finite_positive(s.duration)) fail("loaded with a bad duration", fmt::format("{}", s.duration));
  if (!finite_positive(s.dt) || !finite_positive(s.dt_critical))
    fail("loaded with a bad time step", fmt::format("dt {} critical {}", s.dt, s.dt_critical));
  if (!(s.duration / s.dt < 1.8e19)) fail("steps() would overflow", fmt::format("{} / {}", s.duration, s.dt));
  if (!finite_positive(s.output.every) || !std::isfinite(s.output.vtk_every))
    fail("loaded with bad output intervals", fmt::format("{} {}", s.output.every, s.output.vtk_every));
  const auto& P = s.world.particles;
  for (std::size_t i = 0; i < P.size(); ++i)
    if (!finite3(P.x[i]) || !finite3(P.v[i]) || !finite3(P.omega[i]) || !finite_positive(P.radius[i]) ||
        !finite_positive(P.mass[i]) || !finite_positive(P.inertia[i].minCoeff()) ||
        !std::isfinite(P.inertia[i].maxCoeff()))
      fail("loaded a particle that is not finite",
           fmt::format("particle {}: x ({}, {}, {}) r {} m {} I {}", i, P.x[i].x(), P.x[i].y(), P.x[i].z(), P.radius[i],
                       P.mass[i], P.inertia[i].x()));
  for (const auto& w : s.world.walls)
    if (!finite3(w.point0) || !finite3(w.axis0) || !std::isfinite(w.radius) || !std::isfinite(w.height) ||
        !std::isfinite(w.area))
      fail("loaded a wall that is not finite", w.name);
  for (const auto& m : s.world.materials)
    if (!finite_positive(m.density) || !finite_positive(m.youngs_modulus) || !std::isfinite(m.poisson_ratio))
      fail("loaded a material that is not finite", m.name);
}

/// Loads; an InputError must mention `must_name` (the file it is about).
inline void load(const std::string& scene, const std::vector<std::string>& overrides, const std::string& must_name) {
  try {
    const pavedem::io::Scene s = pavedem::io::load_scene(scene, overrides);
    check_scene(s);
    (void)pavedem::io::describe(s);
    (void)s.steps();
  } catch (const pavedem::InputError& e) {
    const std::string msg = e.what();
    if (msg.find(must_name) == std::string::npos) fail("an InputError that does not name the file", msg);
  } catch (const std::exception& e) {
    fail(fmt::format("an exception other than InputError: {}", typeid(e).name()), e.what());
  } catch (...) {
    fail("a non-standard exception", "");
  }
}

}  // namespace fuzz
