// The gyratory compactor's reports: its block of summary.json, its lines of `pavedem check`, its progress line.
#include <fmt/format.h>

#include <algorithm>
#include <limits>

#include "pavedem/scenarios/gyratory/compactor.hpp"
#include "pavedem/scenarios/gyratory/recorder.hpp"

namespace pavedem {

std::unique_ptr<Recorder> GyratoryCompactor::make_recorder(const std::string& dir, BinaryReader* resume) {
  // The recorder reads the sensors (their unwrapping and sample times are the readings' own state).
  return std::make_unique<GyratoryRecorder>(*this, dir, resume);
}

std::string GyratoryCompactor::status() const {
  return state.phase == Phase::Gyrating ? fmt::format("{} {}/{}", phase_name(), state.gyration, settings.gyrations)
                                        : std::string(phase_name());
}

double GyratoryCompactor::remaining_time(const World& w) const {
  const GyratorySettings& s = settings;
  const double gyrations = s.gyrations / s.frequency();
  switch (state.phase) {
    case Phase::Settling:
      return std::max(0.0, s.settle_max - w.time()) + s.pressure_ramp + gyrations;
    case Phase::Loading:
      return std::max(0.0, state.t_loading + s.pressure_ramp - w.time()) + gyrations;
    case Phase::Gyrating:
      return std::max(0.0, state.t_gyration + gyrations - w.time());
    case Phase::Done:
      return 0.0;
  }
  return -1.0;
}

std::string GyratoryCompactor::results_note(const std::string& dir) const {
  return fmt::format(
      "gyratory results in {0}: gyrations.csv (height, %Gmm per gyration), layers.csv, sensors.csv, "
      "summary.json; snapshots in {0}/gyrations.pvd",
      dir);
}

nlohmann::json GyratoryCompactor::summary(const World& w, double wall_seconds) const {
  const GyratoryCompactor& g = *this;
  const GyratorySettings& s = g.settings;
  const State& f_ = state;
  nlohmann::json j;
  j["volumetric_method"] = g.coarse_estimate ? "coarse_estimate" : "mass_height";
  j["volumetric_method_note"] =
      !g.coarse_estimate ? "%Gmm = 100 x simulated specimen mass / (pi r^2 h) / (Gmm x 1000 kg/m3)"
      : g.mix.fines == FinesMode::Omit
          ? "fines omitted: coarse packing plus fine aggregate and binder volumes from the mix proportions (Chen, "
            "Huang and Shu, Table 2)"
          : "coarse packing plus fine aggregate and binder volumes from the mix proportions (Chen, Huang and Shu, "
            "Table 2); the simulated fines (mastic balls or fine spheres) are part of those volumes";
  const int done = static_cast<int>(f_.height.size()) - 1;
  j["gyrations"] = std::max(done, 0);
  j["gyrations_asked"] = s.gyrations;
  j["phase_final"] = g.phase_name();
  if (!f_.height.empty()) {
    j["height_initial_mm"] = f_.height.front() * 1e3;
    j["height_final_mm"] = f_.height.back() * 1e3;
    j["gmm_percent_final"] = f_.gmm.back();
    j["air_voids_percent_final"] = 100.0 - f_.gmm.back();
  }
  auto at = [&](const char* key, int n) {
    nlohmann::json e;
    e["gyration"] = n;
    if (n >= 0 && static_cast<std::size_t>(n) < f_.gmm.size())
      e["gmm_percent"] = f_.gmm[static_cast<std::size_t>(n)];
    else
      e["gmm_percent"] = nullptr;
    j["gmm_percent_at"][key] = e;
  };
  at("N_ini", s.n_ini);
  at("N_des", s.n_des);
  at("N_max", s.n_max);
  for (std::size_t k = 0; k < g.groups.size(); ++k) {
    j["particles_per_class"][g.groups[k]] = g.group_count[k];
  }
  j["loose_height_mm"] = g.loose_height * 1e3;
  j["mould_diameter_mm"] = 2e3 * s.radius;
  if (!f_.height.empty())
    j["coarse_packing_percent_final"] = 100.0 * g.coarse_volume / (kPi * s.radius * s.radius * f_.height.back());
  if (const double limit = g.coarse_estimate ? coarse_estimate_limit(g.mix) : 0.0; limit > 0.0) {
    j["coarse_estimate_limit_packing_percent"] = 100.0 * limit;
    const double top = f_.gmm.empty() ? 0.0 : *std::max_element(f_.gmm.begin(), f_.gmm.end());
    if (top > 100.0)
      j["volumetric_warning"] = fmt::format(
          "the coarse estimate reads up to {:.2f} %Gmm (negative \"air voids\"): the coarse stones pack above {:.1f} "
          "%, "
          "too densely to leave room for this mix's fines and binder ({:.0f} % of the coarse volume). As Chen, Huang "
          "and Shu read their "
          "Table 2, the fines would push the stones apart: the gradation has no stone-on-stone skeleton, and the "
          "estimate is not an air-void content; simulate the fines for one (mix.fines = \"spheres\" or \"mastic\")",
          top, 100.0 * limit, 100.0 * (1.0 / limit - 1.0));
  }
  j["settled_at_s"] = g.state.t_loading;
  j["settled_by"] = g.state.settled_by_criterion ? "kinetic energy below settle_ke" : "settle_max";
  j["gyration_frequency_sim_hz"] = s.frequency();
  j["speed_up"] = s.speed_up;
  j["density_scaling"] = w.settings.density_scaling;
  j["inertial_number"] = g.inertial_number(w);
  j["inertial_number_note"] =
      "I = 2 pi f theta d sqrt(rho density_scaling / p): f gyrations per simulated s, theta the angle (rad), d the "
      "volume-weighted mean diameter, rho the particles' density, p the pressure; quasi-static below about 1e-3 by "
      "the usual rule, though the built-in default's %Gmm at N = 10 still rises by about 0.2 per halving of I from "
      "2.7e-4 to 3.4e-5 (docs/validation.md)";
  if (done > 0 && f_.wall_at_first >= 0.0) j["wall_seconds_per_gyration"] = (wall_seconds - f_.wall_at_first) / done;
  j["mix"] = {{"mass_kg", g.mix.mass},
              {"simulated_mass_kg", g.specimen_mass},
              {"gmm", g.mix.gmm},
              {"binder_percent", 100.0 * g.mix.binder_fraction},
              {"coarse_volume_cm3", g.coarse_volume * 1e6},
              {"particle_volume_cm3", g.solid_volume * 1e6}};
  for (std::size_t k = 0; k < g.sensors.size(); ++k)
    j["sensors"].push_back({{"name", g.sensors.specs[k].name},
                            {"id", g.sensors.ids[k]},
                            {"height_final_mm", 1e3 * (w.particles.x[w.index_of_id(g.sensors.ids[k])].z() -
                                                       w.walls[g.wall_bottom].point.z())},
                            {"diameter_m", g.sensors.specs[k].diameter},
                            {"rate_hz", g.sensors.specs[k].rate}});
  return j;
}

std::string GyratoryCompactor::describe(const World& w) const {
  std::string out;
  {
    const GyratoryCompactor& g = *this;
    const GyratorySettings& c = g.settings;
    const char* fines = g.mix.fines == FinesMode::Omit     ? "omitted"
                        : g.mix.fines == FinesMode::Mastic ? "mastic balls"
                                                           : "spheres";
    out += fmt::format(
        "  specimen    mix {:.4g} kg (simulated {:.4g} kg), Gmm {:.4g}, fines below {:g} mm {}, %Gmm by {}\n",
        g.mix.mass, g.specimen_mass, g.mix.gmm, g.mix.cutoff * 1e3, fines,
        g.coarse_estimate ? "the Chen, Huang and Shu coarse estimate" : "mass and height");
    if (const double limit = g.coarse_estimate ? coarse_estimate_limit(g.mix) : 0.0; limit > 0.0)
      out += fmt::format(
          "  estimate    reads 100 %Gmm at a coarse packing of {:.1f} % (fines and binder {:.0f} % of the "
          "coarse volume); a denser skeleton has no room for them (Chen, Huang and Shu: no stone-on-stone skeleton)\n",
          100.0 * limit, 100.0 * (1.0 / limit - 1.0));
    std::string classes;
    for (std::size_t k = 0; k < g.groups.size(); ++k)
      classes += fmt::format("{}{}: {}", k ? ", " : "", g.groups[k], g.group_count[k]);
    out += fmt::format("  classes     {}\n", classes);
    for (std::size_t k = 0; k < g.sensors.size(); ++k)
      out += fmt::format("  sensor      {} (particle id {}): {:g} mm, sampled at {:g} Hz of lab time\n",
                         g.sensors.specs[k].name, g.sensors.ids[k], g.sensors.specs[k].diameter * 1e3,
                         g.sensors.specs[k].rate);
    out += fmt::format(
        "  compactor   mould {:g} mm, loose specimen {:.1f} mm tall in {} lift(s); {:g} deg, {:g} rpm x {:g} "
        "= {:g} gyrations per simulated s; {:g} kPa by the {} plate; {} gyrations\n",
        2e3 * c.radius, g.loose_height * 1e3, c.lifts, c.angle * 180.0 / kPi, c.rpm, c.speed_up, c.frequency(),
        c.pressure / 1e3, c.ram_top ? "top" : "bottom", c.gyrations);
    {
      const double I = g.inertial_number(w);
      out += fmt::format("  inertia     inertial number {:.2g} (speed-up x{:g}, density scaling x{:g}){}\n", I,
                         c.speed_up, w.settings.density_scaling,
                         I > 1e-3 ? ": above 1e-3, not quasi-static; inertia shapes the result (lower speed_up or "
                                    "simulation.density_scaling)"
                                  : ", below 1e-3 (the usual quasi-static limit); the default's %Gmm still rises by "
                                    "about 0.2 per halving below it (docs/validation.md)");
    }
    if (!g.sensors.tracked_ids.empty())
      out += fmt::format("  tracked     {} particles near each sensor (tracked.csv)\n", c.track_near);
  }
  return out;
}

}  // namespace pavedem
