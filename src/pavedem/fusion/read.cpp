#include "pavedem/fusion/read.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "pavedem/fusion/component.hpp"

namespace pavedem::fusion {

using config::Range;
using config::Section;
namespace fs = std::filesystem;

void read_fusion(Section& f, const fs::path& base, const SensorSet* g, FusionSettings& st) {
  if (auto lab = f.string("lab_file")) {
    const fs::path full = fs::path(*lab).is_absolute() ? fs::path(*lab) : base / *lab;
    std::error_code ec;
    if (!fs::is_regular_file(full, ec)) f.error("lab_file", fmt::format("cannot open \"{}\"", full.string()));
    st.lab_file = full.string();
  }
  if (auto cal = f.string("stress_calibration")) {
    const fs::path full = fs::path(*cal).is_absolute() ? fs::path(*cal) : base / *cal;
    std::error_code ec;
    if (!fs::is_regular_file(full, ec)) f.error("stress_calibration", fmt::format("cannot open \"{}\"", full.string()));
    st.stress_calibration = full.string();
  }
  st.rate = f.number("rate", 16.0, Range::positive());
  st.start = f.number("start", 0.0, Range::non_negative());
  st.end = f.number("end", 1e300, Range::positive());
  if (st.end <= st.start) f.error("end", fmt::format("{:g} s is not after start = {:g} s", st.end, st.start));
  st.time_offset = f.number("time_offset", 0.0, Range::any());
  st.q_angle = f.number("q_angle", 1.0, Range::non_negative());
  st.q_omega = f.number("q_omega", 100.0, Range::non_negative());
  st.r_angle = f.number("r_angle", 0.01, Range::positive());
  st.r_omega = f.number("r_omega", 1.0, Range::positive());
  st.r_cov = f.number("r_cov", 0.0, Range::any());
  if (st.r_cov * st.r_cov >= st.r_angle * st.r_omega)
    f.error("r_cov", fmt::format("{:g} makes R not positive definite: |r_cov| must be below sqrt(r_angle r_omega) = "
                                 "{:g}",
                                 st.r_cov, std::sqrt(st.r_angle * st.r_omega)));
  st.estimate_r = f.boolean("estimate_r").value_or(false);
  st.lowpass_hz = f.number("lowpass_hz", 0.0, Range::non_negative());
  if (st.lowpass_hz > 0.0 && g)
    for (const SensorSpec& k : g->specs)
      if (st.lowpass_hz >= 0.5 * k.rate)
        f.error("lowpass_hz", fmt::format("{:g} Hz is not below half the sample rate of sensor \"{}\" ({:g} Hz)",
                                          st.lowpass_hz, k.name, k.rate));
  st.shepard_power = f.number("shepard_power", 2.0, Range::positive());
  st.cutoff = f.number("cutoff", 0.0, Range::non_negative());
  const std::string correct = f.choice("correct", {"all", "sensors"}).value_or("all");
  st.correct = correct == "sensors" ? FusionSettings::Correct::Sensors : FusionSettings::Correct::All;
  st.spread = f.choice("spread", {"measurement", "correction"}).value_or("measurement") == "correction"
                  ? FusionSettings::Spread::Correction
                  : FusionSettings::Spread::Measurement;
  st.correct_omega = f.boolean("correct_omega").value_or(true);
  st.stop_at_stream_end = f.choice("on_stream_end", {"continue", "stop"}).value_or("continue") == "stop";
  st.stream_timeout = f.number("stream_timeout", 0.0, Range::non_negative());
  if (auto m = f.sub("map")) {
    if (const toml::table* t = m->table())
      for (const auto& [k, v] : *t) {
        const std::string key(k.str());
        if (auto name = m->string(key)) st.map[key] = *name;
        if (g && std::none_of(g->specs.begin(), g->specs.end(), [&](const SensorSpec& s) { return s.name == key; }))
          m->error(key, fmt::format("the scene has no sensor \"{}\"", key));
      }
    m->finish();
  }
  if (g && g->empty()) f.error("lab_file", "the scene has no [[sensor]] to fuse measurements into");
  f.finish();
}

std::unique_ptr<Component> read_component(Section& f, SceneContext& ctx, Scenario* scenario, bool selected) {
  const bool enabled = f.boolean("enabled").value_or(true);
  SensorSet* sensors = scenario ? scenario->sensor_set() : nullptr;
  if (!selected || (scenario && !sensors)) {
    f.error("enabled", "sensor fusion needs a gyratory specimen with sensors: add [mix], [gyratory] and [[sensor]]");
    f.finish({"lab_file", "rate",    "start",  "end",           "time_offset",        "q_angle",        "q_omega",
              "r_angle",  "r_omega", "r_cov",  "estimate_r",    "stress_calibration", "lowpass_hz",     "shepard_power",
              "cutoff",   "correct", "spread", "correct_omega", "on_stream_end",      "stream_timeout", "map"});
    return nullptr;
  }
  FusionSettings settings;
  read_fusion(f, ctx.base, sensors, settings);
  if (!enabled || !scenario) return nullptr;
  return std::make_unique<FusionComponent>(std::move(settings));
}

}  // namespace pavedem::fusion
