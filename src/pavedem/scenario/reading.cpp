#include "pavedem/scenario/reading.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace pavedem {

int material_ref(config::Section& s, const std::string& key, const World& world, bool required) {
  auto name = s.string(key);
  if (!name) {
    if (required && !s.has(key)) s.error(key, "missing; expected the name of a [[material]]");
    return -1;
  }
  const int m = world.material_index(*name);
  if (m < 0) {
    std::vector<std::string> names;
    for (const auto& mat : world.materials) names.push_back(mat.name);
    const std::string hint = config::nearest(*name, names);
    s.error(key, fmt::format("no [[material]] named \"{}\"{}", *name,
                             hint.empty() ? "" : fmt::format(" (did you mean \"{}\"?)", hint)));
  }
  return m;
}

Vec3 unit_vector(config::Section& s, const std::string& key, const Vec3& fallback) {
  auto v = s.vec3(key);
  if (!v) return fallback;
  if (v->norm() < 1e-300) {
    s.error(key, "must not be the zero vector");
    return fallback;
  }
  return v->normalized();
}

void read_gradation(config::Section& m, MixDesign& mix) {
  using config::Range;
  using config::Section;
  mix.cutoff = m.number("fines_cutoff_mm", 2.36, Range::positive()) * 1e-3;
  const bool sieves = m.has("sieves_mm") || m.has("passing_percent"), bins = m.has("bins");
  if (sieves && bins) {
    m.error("bins", "give the gradation as sieves_mm and passing_percent, or as bins, not both");
    for (const char* k : {"sieves_mm", "passing_percent", "bins"}) m.touch(k);
  }
  if (!sieves && !bins)
    m.error("sieves_mm",
            "missing; give the gradation as sieves_mm = [...] with passing_percent = [...], or as "
            "bins = [{ min_mm = ..., max_mm = ..., percent = ... }, ...]");
  if (sieves && !bins) {
    auto sz = m.numbers("sieves_mm", Range::positive());
    auto pass = m.numbers("passing_percent", Range::closed(0.0, 100.0));
    if (!m.has("sieves_mm")) m.error("sieves_mm", "missing; the sieve sizes in mm, largest first");
    if (!m.has("passing_percent")) m.error("passing_percent", "missing; the percent passing each sieve");
    if (sz && pass) {
      for (double& x : *sz) x *= 1e-3;
      try {
        mix.classes = classes_from_sieves(*sz, *pass, mix.cutoff);
      } catch (const InputError& e) {
        m.error("passing_percent", e.what());
      }
    }
  } else if (bins) {
    std::vector<double> lo, hi, pc;
    for (Section& b : m.subs("bins")) {
      lo.push_back(b.required_number("min_mm", Range::non_negative()) * 1e-3);
      hi.push_back(b.required_number("max_mm", Range::positive()) * 1e-3);
      pc.push_back(b.required_number("percent", Range::closed(0.0, 100.0)));
      b.finish();
    }
    if (std::all_of(lo.begin(), lo.end(), [](double x) { return std::isfinite(x); }) &&
        std::all_of(hi.begin(), hi.end(), [](double x) { return std::isfinite(x); }) &&
        std::all_of(pc.begin(), pc.end(), [](double x) { return std::isfinite(x); })) {
      try {
        mix.classes = classes_from_bins(lo, hi, pc, mix.cutoff);
      } catch (const InputError& e) {
        m.error("bins", e.what());
      }
    }
  }
  mix.binder_fraction = m.required_number("binder_percent", Range{0.0, 100.0, false, true}) / 100.0;
  mix.gsb = m.number("aggregate_gravity", 2.65, Range::positive());
  mix.gb = m.number("binder_gravity", 1.03, Range::positive());
  mix.gmm = std::isfinite(mix.binder_fraction) ? mix.gmm_without_absorption() : 2.5;
  mix.gmm = m.number("gmm", mix.gmm, Range::positive());
}

std::filesystem::path scene_path(const SceneContext& ctx, const std::string& path) {
  const std::filesystem::path p(path);
  return p.is_absolute() ? p : ctx.base / p;
}

}  // namespace pavedem
