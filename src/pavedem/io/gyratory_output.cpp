#include "pavedem/io/gyratory_output.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <iterator>

namespace pavedem::io {

namespace {
void put_series(BinaryWriter& w, const std::vector<std::pair<double, std::string>>& s) {
  w.put<std::uint64_t>(s.size());
  for (const auto& [t, name] : s) w.put(t), w.put_string(name);
}
void get_series(BinaryReader& r, std::vector<std::pair<double, std::string>>& s) {
  const auto n = r.get<std::uint64_t>();
  if (n > (1u << 24)) throw InputError("the checkpoint is truncated or corrupt");
  s.clear();
  for (std::uint64_t k = 0; k < n; ++k) {
    const double t = r.get<double>();
    s.emplace_back(t, r.get_string());
  }
}
}  // namespace

void GyratoryFiles::save(BinaryWriter& w) const {
  for (auto v : csv_size) w.put(v);
  put_series(w, vtk);
  put_series(w, walls_vtk);
  w.put_vector(height);
  w.put_vector(gmm);
  w.put(wall_at_first);
}

void GyratoryFiles::load(BinaryReader& r) {
  for (auto& v : csv_size) r.get(v);
  get_series(r, vtk);
  get_series(r, walls_vtk);
  r.get_vector(height);
  r.get_vector(gmm);
  r.get(wall_at_first);
}

GyratoryRecorder::GyratoryRecorder(const GyratoryCompactor& g, const std::string& dir, const GyratoryFiles* resume,
                                   const fusion::SensorFusion* fusion)
    : dir_(dir) {
  auto open = [&](const char* name, const char* header, int k) {
    const std::string path = dir + "/" + name;
    if (resume) return CsvWriter::reopen(path, resume->csv_size[k]);
    return CsvWriter(path, header);
  };
  gyrations_ = open("gyrations.csv",
                    "gyration,height_mm,gmm_percent,air_voids_percent,pressure_kpa,ram_force_n,time,lab_time", 0);
  layers_ = open("layers.csv", "gyration,layer,z_mid_mm,packing_fraction", 1);
  sensors_ = open("sensors.csv",
                  "time,sensor,angle_x_deg,angle_y_deg,angle_z_deg,omega_x,omega_y,omega_z,acc_x,acc_y,acc_z,"
                  "stress_x_kpa,stress_y_kpa,stress_z_kpa",
                  2);
  if (!g.tracked_ids.empty()) tracked_ = open("tracked.csv", "time,particle,sensor,angle_x_deg,angle_y_deg,angle_z_deg", 3);
  if (fusion) fusion_ = open("fusion.csv", fusion::SensorFusion::kCsvHeader, 4);
  if (resume) f_ = *resume;
}

void GyratoryRecorder::write_layers(const World& w, const GyratoryCompactor& g, int n, double height) {
  std::vector<double> z;
  const std::vector<double> pf = g.layer_packing(w, g.settings.layers, z, height);
  std::string rows;
  for (std::size_t k = 0; k < pf.size(); ++k)
    fmt::format_to(std::back_inserter(rows), "{},{},{:.9g},{:.9g}\n", n, k, z[k] * 1e3, pf[k]);
  layers_.write(rows);
  layers_.flush();
}

int GyratoryRecorder::after_step(World& w, GyratoryCompactor& g, fusion::SensorFusion* fusion) {
  const bool settling = g.state.phase == GyratoryCompactor::Phase::Settling;
  const int n = g.after_step(w);
  if (settling && g.state.phase != GyratoryCompactor::Phase::Settling) {
    // Settled: the specimen as the pour left it, before the top plate (only just sent down) touches it.
    const auto& L = g.settings.layers_at;
    if (std::binary_search(L.begin(), L.end(), GyratoryCompactor::kSettled))
      write_layers(w, g, GyratoryCompactor::kSettled, g.particle_height(w));
    const auto& V = g.settings.vtk_at;
    if (std::binary_search(V.begin(), V.end(), GyratoryCompactor::kSettled)) snapshot(w, g, GyratoryCompactor::kSettled);
  }
  const double t = w.time(), dt = w.dt();
  if (g.recording() && fusion && fusion->due(g.lab_time(t), 0.5 * dt * g.settings.speed_up)) {
    std::string rows;
    fusion->update(w, g, g.lab_time(t), rows);
    if (!rows.empty()) fusion_.write(rows);
  }
  if (g.recording()) {
    std::string rows, tracked;
    for (std::size_t k = 0; k < g.sensors.size(); ++k) {
      if (t < g.next_sample(k) - 0.5 * dt) continue;
      const double lab = g.lab_time(t);
      for (std::size_t m = 0; m < g.tracked_ids.size(); ++m) {
        if (g.tracked_sensor[m] != k) continue;
        const Vec3 a = g.read_tracked(w, m);
        fmt::format_to(std::back_inserter(tracked), "{:.9g},{},{},{:.9g},{:.9g},{:.9g}\n", lab, g.tracked_ids[m],
                       g.sensors[k].name, a.x(), a.y(), a.z());
      }
      const SensorReading s = g.read_sensor(w, k);
      fmt::format_to(std::back_inserter(rows),
                     "{:.9g},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", lab,
                     g.sensors[k].name, s.angle_deg.x(), s.angle_deg.y(), s.angle_deg.z(), s.omega_deg_s.x(),
                     s.omega_deg_s.y(), s.omega_deg_s.z(), s.acc.x(), s.acc.y(), s.acc.z(), s.stress_kpa.x(),
                     s.stress_kpa.y(), s.stress_kpa.z());
    }
    if (!rows.empty()) sensors_.write(rows);
    if (!tracked.empty()) tracked_.write(tracked);
  }
  if (n < 0) return n;
  const double h = g.height(w), force = g.ram_force(w);
  const Volumetrics v = g.volumetrics(w);
  const double area = kPi * g.settings.radius * g.settings.radius;
  gyrations_.write(fmt::format("{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", n, h * 1e3, v.gmm_percent,
                               v.air_voids_percent, force / area / 1e3, force, t, g.lab_time(t)));
  gyrations_.flush();
  f_.height.push_back(h);
  f_.gmm.push_back(v.gmm_percent);
  if (std::binary_search(g.settings.layers_at.begin(), g.settings.layers_at.end(), n)) write_layers(w, g, n);
  if (std::binary_search(g.settings.vtk_at.begin(), g.settings.vtk_at.end(), n)) snapshot(w, g, n);
  return n;
}

void GyratoryRecorder::snapshot(const World& w, const GyratoryCompactor& g, int n) {
  const std::size_t np = w.particles.size();
  std::vector<std::int32_t> cls(np, -1), sensor(np, 0);
  for (std::size_t id = 0; id < np && id < g.group_of_id.size(); ++id) cls[id] = g.group_of_id[id];
  for (std::int64_t id : g.sensor_ids) sensor[static_cast<std::size_t>(id)] = 1;
  // gyration_000016.vtp; the settled specimen: gyration_settled.vtp (and so for the walls and contacts).
  const std::string tag = n == GyratoryCompactor::kSettled ? std::string("settled") : fmt::format("{:06}", n);
  const std::string name = "gyration_" + tag + ".vtp";
  write_particles_vtp(dir_ + "/" + name, w, {{"size_class", cls}, {"sensor", sensor}});
  f_.vtk.push_back({static_cast<double>(n), name});
  write_pvd(dir_ + "/gyrations.pvd", f_.vtk);
  const std::string wname = "gyration_walls_" + tag + ".vtp";
  write_walls_vtp(dir_ + "/" + wname, w, 2.4 * g.settings.radius);
  f_.walls_vtk.push_back({static_cast<double>(n), wname});
  write_pvd(dir_ + "/gyration_walls.pvd", f_.walls_vtk);
  // The contact network at the same gyration: a table for `pavedem analyze` and force-chain lines for ParaView.
  write_contacts_csv(dir_ + "/contacts_g" + tag + ".csv", w);
  write_contacts_vtp(dir_ + "/contacts_g" + tag + ".vtp", w);
}

void GyratoryRecorder::mark(GyratoryFiles& f) {
  gyrations_.flush();
  layers_.flush();
  sensors_.flush();
  f_.csv_size[0] = gyrations_.size();
  f_.csv_size[1] = layers_.size();
  f_.csv_size[2] = sensors_.size();
  if (tracked_.is_open()) tracked_.flush(), f_.csv_size[3] = tracked_.size();
  if (fusion_.is_open()) fusion_.flush(), f_.csv_size[4] = fusion_.size();
  f = f_;
}

nlohmann::json GyratoryRecorder::summary(const World& w, const GyratoryCompactor& g, double wall_seconds) const {
  const GyratorySettings& s = g.settings;
  nlohmann::json j;
  j["volumetric_method"] = g.coarse_estimate ? "coarse_estimate" : "mass_height";
  j["volumetric_method_note"] =
      g.coarse_estimate ? "fines omitted: coarse packing plus fine aggregate and binder volumes from the mix "
                          "proportions (seed 004, Table 2)"
                        : "%Gmm = 100 x simulated specimen mass / (pi r^2 h) / (Gmm x 1000 kg/m3)";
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
    if (n >= 0 && static_cast<std::size_t>(n) < f_.gmm.size()) e["gmm_percent"] = f_.gmm[static_cast<std::size_t>(n)];
    else e["gmm_percent"] = nullptr;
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
          "the coarse estimate reads up to {:.2f} %Gmm (negative \"air voids\"): the coarse stones pack above {:.1f} %, "
          "too densely to leave room for this mix's fines and binder ({:.0f} % of the coarse volume). As seed 004 reads its "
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
  if (done > 0 && f_.wall_at_first >= 0.0)
    j["wall_seconds_per_gyration"] = (wall_seconds - f_.wall_at_first) / done;
  j["mix"] = {{"mass_kg", g.mix.mass},
              {"simulated_mass_kg", g.specimen_mass},
              {"gmm", g.mix.gmm},
              {"binder_percent", 100.0 * g.mix.binder_fraction},
              {"coarse_volume_cm3", g.coarse_volume * 1e6},
              {"particle_volume_cm3", g.solid_volume * 1e6}};
  for (std::size_t k = 0; k < g.sensors.size(); ++k)
    j["sensors"].push_back({{"name", g.sensors[k].name},
                            {"id", g.sensor_ids[k]},
                            {"height_final_mm",
                             1e3 * (w.particles.x[w.index_of_id(g.sensor_ids[k])].z() -
                                    w.walls[g.wall_bottom].point.z())},
                            {"diameter_m", g.sensors[k].diameter},
                            {"rate_hz", g.sensors[k].rate}});
  return j;
}

}  // namespace pavedem::io
