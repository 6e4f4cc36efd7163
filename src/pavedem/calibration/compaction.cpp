#include "pavedem/calibration/compaction.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "pavedem/core/files.hpp"
#include "pavedem/calibration/cells.hpp"
#include "pavedem/core/types.hpp"
#include "pavedem/io/readers.hpp"
#include "pavedem/io/scene.hpp"
#include "pavedem/io/study.hpp"
#include "pavedem/io/sweep.hpp"

namespace pavedem::calibration {

namespace fs = std::filesystem;
using nlohmann::json;

CompactionLab read_compaction_lab(const std::string& path) {
  return parse_compaction_lab(read_text(path, "lab compaction file"), path);
}

CompactionLab parse_compaction_lab(const std::string& text, const std::string& source) {
  CompactionLab lab;
  lab.source = source;
  ErrorList errors;
  auto error = [&](std::size_t line, int column, const std::string& msg) {
    errors.add(fmt::format("{}: {}", at(source, line, column), msg));
  };
  const CellTable table = read_cells(text);
  const std::vector<std::string>& header = table.header;
  if (header.empty())
    throw InputError(fmt::format(
        "{}: no header line; a lab compaction file starts with the columns gyration,gmm_percent (or height_mm)",
        source));
  const int c_gyr = column_of(header, "gyration"), c_w = column_of(header, "weight");  // 1-based columns
  int c_val = column_of(header, "gmm_percent");
  lab.quantity = "gmm_percent";
  if (!c_val) {
    c_val = column_of(header, "height_mm");
    lab.quantity = "height_mm";
  }
  if (!c_gyr || !c_val)
    throw InputError(fmt::format(
        "{}: missing column{} {} (the header has: {}); a lab compaction file needs the columns gyration and "
        "gmm_percent or height_mm (and optionally weight)",
        at(source, table.header_line), !c_gyr && !c_val ? "s" : "",
        !c_gyr && !c_val ? "'gyration', 'gmm_percent' or 'height_mm'"
        : !c_gyr         ? "'gyration'"
                         : "'gmm_percent' or 'height_mm'",
        fmt::join(header, ", ")));
  for (const CellTable::Row& row : table.rows) {
    const std::size_t line_no = row.line;
    if (!row.problem.empty()) {
      error(line_no, 0, row.problem);
      continue;
    }
    const std::vector<std::string>& cells = row.cells;
    double g = 0.0, v = 0.0, w = 1.0;
    bool ok = true;
    const std::string& gc = cells[c_gyr - 1];
    if (!parse_number(gc, g) || g < 0.0 || g != std::floor(g) || g > 1e6) {
      error(line_no, c_gyr, fmt::format("column 'gyration': '{}' is not a whole number of gyrations >= 0", gc));
      ok = false;
    } else if (!lab.gyrations.empty() && static_cast<int>(g) <= lab.gyrations.back()) {
      error(line_no, c_gyr,
            fmt::format("column 'gyration': {} after {} (line {}): the gyrations must increase", gc,
                        lab.gyrations.back(), lab.lines.back()));
      ok = false;
    }
    const std::string& vc = cells[c_val - 1];
    if (!parse_number(vc, v)) {
      error(line_no, c_val, fmt::format("column '{}': '{}' is not a number", lab.quantity, vc));
      ok = false;
    } else if (lab.quantity == "gmm_percent" ? !(v > 0.0 && v <= 100.0) : !(v > 0.0)) {
      error(line_no, c_val,
            fmt::format("column '{}': {:g} {}", lab.quantity, v,
                        lab.quantity == "gmm_percent" ? "%: a %Gmm must lie in (0, 100]" : "mm: a height must be > 0"));
      ok = false;
    }
    if (c_w) {
      const std::string& wc = cells[c_w - 1];
      if (!parse_number(wc, w) || w < 0.0) {
        error(line_no, c_w, fmt::format("column 'weight': '{}' is not a number >= 0", wc));
        ok = false;
      }
    }
    if (!ok) continue;
    lab.gyrations.push_back(static_cast<int>(g));
    lab.values.push_back(v);
    lab.weights.push_back(w);
    lab.lines.push_back(line_no);
  }
  errors.throw_if_any();
  if (lab.gyrations.empty()) throw InputError(fmt::format("{}: no data rows after the header", source));
  double wsum = 0.0;
  for (const double w : lab.weights) wsum += w;
  if (!(wsum > 0.0)) throw InputError(fmt::format("{}: every weight is 0", source));
  if (lab.gyrations.back() < 1)
    throw InputError(
        fmt::format("{}:{}: the last gyration is 0: a curve needs gyrations >= 1", source, lab.lines.back()));
  return lab;
}

CompactionParam parse_compaction_param(const std::string& arg) {
  CompactionParam p;
  p.arg = arg;
  const std::string form = "KEY=LO:HI, a scene key as --set takes it and its bounds";
  const auto eq = arg.find('=');
  if (eq == std::string::npos || eq == 0) throw InputError(fmt::format("--param {}: not of the form {}", arg, form));
  p.key = trim(arg.substr(0, eq));
  const std::string range = arg.substr(eq + 1);
  const auto colon = range.find(':');
  if (colon == std::string::npos) throw InputError(fmt::format("--param {}: no ':' in LO:HI ({})", arg, form));
  const std::string lo = trim(range.substr(0, colon)), hi = trim(range.substr(colon + 1));
  if (!parse_number(lo, p.lo)) throw InputError(fmt::format("--param {}: LO '{}' is not a finite number", arg, lo));
  if (!parse_number(hi, p.hi)) throw InputError(fmt::format("--param {}: HI '{}' is not a finite number", arg, hi));
  if (!(p.lo < p.hi)) throw InputError(fmt::format("--param {}: LO must be < HI", arg));
  if (p.key == "simulation.seed" || p.key == "gyratory.gyrations")
    throw InputError(
        fmt::format("--param {}: {} is set by the calibration itself (the replicates' seeds, the lab "
                    "file's last gyration)",
                    arg, p.key));
  return p;
}

std::string toml_float(double x) {
  std::string s = fmt::format("{}", x);
  if (s.find_first_of(".eEni") == std::string::npos) s += ".0";
  return s;
}

int calibrate_compaction(const CalibrateCompactionOptions& opt) {
  const CompactionLab lab = read_compaction_lab(opt.lab);
  if (opt.params.empty()) throw InputError("no --param KEY=LO:HI given: nothing to calibrate");
  if (opt.method != "tpe" && opt.method != "random")
    throw InputError(fmt::format("--method {}: the methods are tpe and random", opt.method));
  std::vector<CompactionParam> params;
  for (const std::string& a : opt.params) {
    params.push_back(parse_compaction_param(a));
    for (std::size_t i = 0; i + 1 < params.size(); ++i)
      if (params[i].key == params.back().key)
        throw InputError(fmt::format("--param {}: the key {} is given twice", a, params.back().key));
  }
  const std::string text = read_text(opt.scene, "scene file");
  {
    toml::table root;
    try {
      root = toml::parse(text, opt.scene);
    } catch (const toml::parse_error&) {
      // load_scene below reports it with line and column
    }
    if (!root.empty() && !root.contains("gyratory"))
      throw InputError(
          fmt::format("{}: not a gyratory scene (no [gyratory] table): pavedem calibrate compaction "
                      "fits a gyratory compaction curve",
                      opt.scene));
  }
  const std::string gyr = fmt::format("gyratory.gyrations={}", lab.gyrations.back());
  io::load_scene(opt.scene, {gyr});  // the scene itself, with the lab's gyrations
  for (const CompactionParam& p : params) {
    for (const double v : {p.lo, p.hi}) {
      try {
        io::load_scene(opt.scene, {gyr, p.key + "=" + toml_float(v)});
      } catch (const InputError& e) {
        throw InputError(fmt::format("--param {}: the scene refuses {}={}: {}", p.arg, p.key, toml_float(v), e.what()));
      }
    }
  }

  const fs::path out = fs::absolute(fs::path(opt.out_dir)).lexically_normal();
  std::error_code ec;
  fs::create_directories(out / "cases", ec);
  if (ec) throw InputError(fmt::format("cannot create the calibration folder {}: {}", out.string(), ec.message()));
  const json runner = io::runner_plan(opt.workers, opt.threads_per_case, opt.scheduler, opt.store, opt.retries,
                                      opt.worker_pavedem, opt.plots);
  const int workers = runner["workers"].get<int>();
  json jparams = json::array();
  for (const CompactionParam& p : params) jparams.push_back({{"key", p.key}, {"lo", p.lo}, {"hi", p.hi}});
  json plan = {{"lab",
                {{"source", fs::absolute(opt.lab).lexically_normal().string()},
                 {"quantity", lab.quantity},
                 {"gyrations", lab.gyrations},
                 {"values", lab.values},
                 {"weights", lab.weights}}},
               {"scene", fs::absolute(opt.scene).lexically_normal().string()},
               {"scene_text", text},
               {"params", jparams},
               {"fixed_overrides", {gyr}},
               {"base_hash", io::scene_hash(text, opt.scene, {gyr})},
               {"replicates", opt.replicates},
               {"budget", opt.budget},
               {"batch", opt.batch > 0 ? opt.batch : std::max(2, workers)},
               {"method", opt.method},
               {"optimiser_seed", opt.optimiser_seed},
               {"out", out.string()}};
  plan.update(runner);
  const std::string plan_path = (out / "calibration_plan.json").string();
  write_atomic(plan_path, plan.dump(2) + "\n");
  const int code = io::run_python_driver("pavedem.calibrate", plan_path);
  if (code != 0 && code != 3) return code;

  // DIR/calibrated.toml: the scene with the best values (the driver's DIR/calibration.json), checked as
  // `pavedem check` checks it.
  std::ifstream jin(out / "calibration.json");
  if (!jin) return code;
  const json result = json::parse(jin, nullptr, false);
  if (result.is_discarded() || !result.contains("best") || result["best"].is_null()) return code;
  toml::table root = toml::parse(text, opt.scene);
  std::vector<std::string> sets;
  std::string header = fmt::format(
      "# The scene {} with the values calibrated by `pavedem calibrate compaction` to the lab file {}\n"
      "# (objective: RMS difference of {} = {:.6g}; DIR/calibration.json has the history and the ranges):\n",
      fs::absolute(opt.scene).lexically_normal().string(), fs::absolute(opt.lab).lexically_normal().string(),
      lab.quantity, result["best"]["objective"].get<double>());
  for (const CompactionParam& p : params) {
    const double v = result["best"]["parameters"][p.key].get<double>();
    sets.push_back(p.key + "=" + toml_float(v));
    header += fmt::format("#   {} = {}\n", p.key, toml_float(v));
  }
  for (const std::string& s : sets) io::detail::apply_override(root, s);
  std::ostringstream os;
  os << toml::toml_formatter{root};
  const std::string calibrated = header + "\n" + os.str() + "\n";
  // Checked as the scene's own folder sees it (the files it names by relative paths are found there).
  io::load_scene(opt.scene, {}, &calibrated);
  write_atomic((out / "calibrated.toml").string(), calibrated);
  std::fprintf(stderr, "pavedem: calibrated scene in %s\n", (out / "calibrated.toml").string().c_str());
  return code;
}

}  // namespace pavedem::calibration
