#include "pavedem/io/analyze.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>

#include "pavedem/analysis/network.hpp"
#include "pavedem/analysis/sensor_file.hpp"
#include "pavedem/core/files.hpp"
#include "pavedem/core/subprocess.hpp"
#include "pavedem/core/types.hpp"
#include "pavedem/core/version.hpp"
#include "pavedem/io/report_py.hpp"
#include "pavedem/scenarios/registry.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace pavedem::io {

namespace {

/// The scenario whose run folder `run` is: the one its summary.json names, else the first whose first file is there
/// (a run stopped before its summary was written), or null.
const ScenarioEntry* scenario_of_run(const fs::path& run, const json& summary) {
  if (summary.contains("scenario") && summary["scenario"].is_string()) {
    for (const ScenarioEntry& e : scenarios())
      if (e.name == summary["scenario"].get<std::string>()) return &e;
    return nullptr;
  }
  std::error_code ec;
  for (const ScenarioEntry& e : scenarios())
    if (!e.files.empty() && fs::exists(run / e.files.front(), ec)) return &e;
  return nullptr;
}

}  // namespace

AnalyzeResult analyze(const AnalyzeOptions& o) {
  std::optional<analysis::StressCalibration> calibration;
  if (!o.stress_calibration.empty()) calibration = analysis::StressCalibration::load(o.stress_calibration);
  if (o.run_dir.empty() && o.sensor_file.empty())
    throw InputError("pavedem analyze needs a run folder or --sensor-file (or both)");
  if (!o.run_dir.empty() && !fs::is_directory(o.run_dir))
    throw InputError(fmt::format("{}: no such run folder", o.run_dir));
  if (o.rpm < 0.0 || !std::isfinite(o.rpm)) throw InputError(fmt::format("--rpm {}: must be > 0", o.rpm));
  AnalyzeResult res;
  res.out_dir =
      !o.out_dir.empty() ? o.out_dir
      : !o.run_dir.empty()
          ? o.run_dir
          : (fs::path(o.sensor_file).parent_path() / (fs::path(o.sensor_file).stem().string() + "_analysis")).string();
  fs::create_directories(res.out_dir);
  RunAnalysis ra(o);
  ra.calibration = calibration ? &*calibration : nullptr;
  ra.run = o.run_dir;
  ra.out = res.out_dir;
  const fs::path& out = ra.out;
  json& j = ra.result;
  j["pavedem_version"] = version();
  j["git_commit"] = git_commit();
  j["methods"] = {
      {"relative_rotation",
       "peak minus valley of each unwrapped Euler angle within a gyration cycle; rr_deg = "
       "sqrt(rr_x^2 + rr_y^2 + rr_z^2); cycles with under 90 % of their time covered by samples "
       "are left out"},
      {"transition_cycle",
       "break point of a continuous two-segment least-squares fit of rr_deg against the cycle "
       "number, rounded to the nearest cycle"},
      {"stabilised_relative_rotation", "mean rr_deg over the cycles after the transition cycle"},
      {"percent_relative_rotation", "smallest rr_deg over the last 10 % of the cycles / rr_deg of the cycle x 100"}};

  // The run's summary and the scenario that made it.
  const ScenarioEntry* scenario = nullptr;
  if (!o.run_dir.empty()) {
    const fs::path sp = ra.run / "summary.json";
    try {
      std::ifstream in(sp);
      if (in) ra.summary = json::parse(in);
    } catch (const std::exception& e) {
      res.warnings.push_back(fmt::format("{}: unreadable ({})", sp.string(), e.what()));
    }
    scenario = scenario_of_run(ra.run, ra.summary);
  }
  const bool both = !o.run_dir.empty() && !o.sensor_file.empty();
  ra.model_prefix = both ? "model:" : "";
  ra.warnings = std::move(res.warnings);

  // The scenario's own measures (the gyratory volumetrics and model sensors), then a lab file's sensors, then each
  // component's (the fusion comparison).
  if (scenario && scenario->analyze) scenario->analyze(ra);
  if (!o.sensor_file.empty()) {
    const analysis::SensorFile f = analysis::read_sensor_file(o.sensor_file, ra.calibration);
    for (const auto& w : f.warnings) ra.warnings.push_back(w);
    const double rpm = o.rpm > 0.0 ? o.rpm : 30.0;
    if (o.rpm <= 0.0) ra.warnings.push_back("--rpm not given: the lab file is taken at 30 rpm");
    j["lab_file"] = {{"path", o.sensor_file},
                     {"rpm", rpm},
                     {"rows_read", f.rows_read},
                     {"rows_used", f.rows_used},
                     {"angles_from_quaternion", f.from_quaternion}};
    ra.add_sensors(f, "lab", 60.0 / rpm, std::nullopt, both ? "lab:" : "");
  }
  if (!o.run_dir.empty())
    for (const ComponentEntry& c : components())
      if (c.analyze && ra.summary.contains(c.name)) c.analyze(ra);
  if (!o.baseline.empty() && !ra.baseline_used)
    ra.warnings.push_back("--baseline is for a run with [fusion] and its gyration timing: ignored");
  if (j.contains("sensors") || !o.sensor_file.empty() || (!o.run_dir.empty() && has_sensor_rows(ra.run)))
    write_atomic((out / "relative_rotation.csv").string(),
                 "sensor,gyration,rr_x_deg,rr_y_deg,rr_z_deg,rr_deg,percent_rr,source\n" + ra.rotation_rows());
  res.warnings = std::move(ra.warnings);

  // Which particles get their contact stress: those asked for, else the scenario's choice (the sensors).
  std::vector<std::pair<long long, std::string>> chosen;
  for (long long id : o.particles) chosen.push_back({id, std::to_string(id)});
  if (chosen.empty()) chosen = ra.stress_particles;

  // Contact networks written by the run (contacts_*.csv).
  std::string stress_rows;
  if (!o.run_dir.empty()) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(o.run_dir)) {
      const std::string n = e.path().filename().string();
      if (n.rfind("contacts_", 0) == 0 && e.path().extension() == ".csv") files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    std::string pdf_rows, dir_rows;
    for (const fs::path& p : files) {
      const auto t = read_table(p);
      const std::vector<std::string> need = {"x", "y", "z", "nx", "ny", "nz", "fn"};
      if (!t || !std::all_of(need.begin(), need.end(), [&](const std::string& c) { return t->has(c); })) {
        res.warnings.push_back(
            fmt::format("{}: not a contact file (needs columns x,y,z,nx,ny,nz,fn); skipped", p.string()));
        continue;
      }
      std::vector<analysis::ContactSample> c;
      double zlo = 1e300, zhi = -1e300;
      const bool wall_col = t->has("j_wall");
      for (std::size_t k = 0; k < t->rows; ++k) {
        if (wall_col && t->col.at("j_wall")[k] > 0.5) continue;  // particle-particle contacts only
        const Vec3 x(t->col.at("x")[k], t->col.at("y")[k], t->col.at("z")[k]);
        const Vec3 n(t->col.at("nx")[k], t->col.at("ny")[k], t->col.at("nz")[k]);
        const double fn = t->col.at("fn")[k];
        if (!x.allFinite() || !n.allFinite() || !std::isfinite(fn) || fn <= 0.0) continue;
        c.push_back({x, n, fn});
        zlo = std::min(zlo, x.z()), zhi = std::max(zhi, x.z());
      }
      std::size_t particles = 0;
      if (t->has("particles") && t->rows > 0) particles = static_cast<std::size_t>(t->col.at("particles")[0]);
      // Contact stress of the chosen particles (needs the force vector and radii: fx, fy, fz, ri, rj).
      const bool full = t->has("fx") && t->has("fy") && t->has("fz") && t->has("ri") && t->has("rj") && t->has("i") &&
                        t->has("j") && t->has("overlap");
      for (const auto& [id, label] : chosen) {
        if (!full) break;
        std::vector<analysis::ParticleLoad> loads;
        Vec3 centre = Vec3::Zero();
        double radius = 0.0;
        for (std::size_t k = 0; k < t->rows; ++k) {
          const bool wall = wall_col && t->col.at("j_wall")[k] > 0.5;
          const bool as_i = static_cast<long long>(t->col.at("i")[k]) == id;
          const bool as_j = !wall && static_cast<long long>(t->col.at("j")[k]) == id;
          if (!as_i && !as_j) continue;
          const Vec3 x(t->col.at("x")[k], t->col.at("y")[k], t->col.at("z")[k]);
          const Vec3 n(t->col.at("nx")[k], t->col.at("ny")[k], t->col.at("nz")[k]);
          const Vec3 f(t->col.at("fx")[k], t->col.at("fy")[k], t->col.at("fz")[k]);
          const double ov = t->col.at("overlap")[k];
          radius = as_i ? t->col.at("ri")[k] : t->col.at("rj")[k];
          centre = as_i ? Vec3(x - (radius - 0.5 * ov) * n) : Vec3(x + (radius - 0.5 * ov) * n);
          loads.push_back({x, as_i ? f : Vec3(-f)});
        }
        const std::string key = p.stem().string().substr(9);
        if (loads.empty()) {
          stress_rows += fmt::format("{},{},{},0,0,0,0,0,0,0,0,0,0,0\n", key, label, id);
          continue;
        }
        const analysis::ParticleStress st = analysis::particle_stress(centre, radius, loads);
        const Eigen::Matrix3d& sg = st.sigma;
        stress_rows += fmt::format(
            "{},{},{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", key, label, id,
            st.contacts, st.mean / 1e3, st.von_mises / 1e3, st.principal[0] / 1e3, st.principal[2] / 1e3,
            sg(0, 0) / 1e3, sg(1, 1) / 1e3, sg(2, 2) / 1e3, sg(0, 1) / 1e3, sg(0, 2) / 1e3, sg(1, 2) / 1e3);
      }
      if (!full && !chosen.empty())
        res.warnings.push_back(
            fmt::format("{}: no force vectors and radii (fx,fy,fz,ri,rj): no particle stress", p.string()));
      const analysis::NetworkStats s = analysis::network_stats(c, particles, zlo, zhi);
      const std::string key = p.stem().string().substr(9);
      json e = {{"file", p.filename().string()},
                {"contacts", s.contacts},
                {"mean_normal_force_n", s.mean_fn},
                {"strong_share_upper", s.strong_share[0]},
                {"strong_share_middle", s.strong_share[1]},
                {"strong_share_lower", s.strong_share[2]},
                {"strong_share_all", s.strong_share_all},
                {"fabric",
                 {{s.fabric(0, 0), s.fabric(0, 1), s.fabric(0, 2)},
                  {s.fabric(1, 0), s.fabric(1, 1), s.fabric(1, 2)},
                  {s.fabric(2, 0), s.fabric(2, 1), s.fabric(2, 2)}}},
                {"fabric_eigenvalues", {s.fabric_eigen[0], s.fabric_eigen[1], s.fabric_eigen[2]}},
                {"fabric_anisotropy", s.anisotropy}};
      if (particles > 0) e["coordination_number"] = s.coordination;
      j["networks"][key] = e;
      for (std::size_t b = 0; b < s.pdf_density.size(); ++b)
        pdf_rows += fmt::format("{},{:.6g},{:.6g},{:.9g}\n", key, s.pdf_edges[b], s.pdf_edges[b + 1], s.pdf_density[b]);
      for (int b = 0; b < s.bins.count(); ++b) {
        const Vec3 d = s.bins.centre(b);
        dir_rows += fmt::format("{},{},{:.6f},{:.6f},{:.6f},{},{:.9g}\n", key, b, d.x(), d.y(), d.z(),
                                s.directional_count[b], s.directional[b]);
      }
    }
    if (!stress_rows.empty())
      write_atomic((out / "particle_stress.csv").string(),
                   "network,particle,id,contacts,mean_stress_kpa,von_mises_kpa,s1_kpa,s3_kpa,sxx_kpa,syy_kpa,szz_kpa,"
                   "sxy_kpa,sxz_kpa,syz_kpa\n" +
                       stress_rows);
    if (!files.empty()) {
      write_atomic((out / "force_pdf.csv").string(), "network,bin_lo,bin_hi,density\n" + pdf_rows);
      write_atomic((out / "directional_force.csv").string(),
                   "network,bin,dir_x,dir_y,dir_z,count,fn_over_f0\n" + dir_rows);
    }
  }
  j["warnings"] = res.warnings;
  write_atomic((out / "analysis.json").string(), j.dump(2) + "\n");

  if (o.plots) {
    // report.py (embedded at build time) draws the PNGs and report.html from the files above.
    std::vector<std::string> args = {out.string()};
    if (!o.run_dir.empty()) args.insert(args.end(), {"--run", o.run_dir});
    const ScriptRun py = run_python_script(kReportPy, (out / ".report.py").string(), args, o.interrupted);
    if (py.status == kChildInterrupted) {
      throw InterruptedError(
          fmt::format("stopped by a signal while drawing the plots of {}; the results written so far "
                      "are whole: `pavedem analyze {}` makes the report",
                      out.string(), o.run_dir.empty() ? out.string() : o.run_dir));
    }
    res.report_written = py.status == 0 && fs::exists(out / "report.html");
    if (!res.report_written)
      res.warnings.push_back(
          fmt::format("the plots and report.html could not be made (needs {} with "
                      "python3-matplotlib): {}",
                      py.python, py.log.empty() ? "no output" : py.log));
  }
  return res;
}

}  // namespace pavedem::io
