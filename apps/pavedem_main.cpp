// The pavedem command line: `pavedem run [SCENE.toml]`, `pavedem check [SCENE.toml]`, `pavedem resume RUN_DIR`,
// `pavedem analyze [RUN_DIR] [--sensor-file LAB.csv]`, `pavedem sweep STUDY.toml`. Without a scene, `run` and `check`
// take the built-in default (examples/default.toml, compiled in: a gyratory specimen with two sensors).
// `pavedem calibrate modulus DATA.csv --temperature T --out DIR`: Burger's constants from a dynamic-modulus test.
// `pavedem calibrate compaction --lab LAB.csv --scene SCENE.toml --param KEY=LO:HI ... --out DIR`: scene keys fitted
// to a lab gyratory compaction curve, the candidates run on Dask as a sweep's runs.
// Exit codes: 0 success, 2 bad input, 3 the simulation failed, 4 interrupted (checkpoint written), 5 a calibration's
// fit did not converge, 1 any other error; for `sweep`, 3 some of its runs failed, 4 stopped (its table holds the
// runs finished).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>

#include "pavedem/calibration/compaction.hpp"
#include "pavedem/calibration/fit.hpp"
#include "pavedem/calibration/modulus_outputs.hpp"
#include "pavedem/core/version.hpp"
#include "pavedem/fusion/component.hpp"
#include "pavedem/fusion/synthetic.hpp"
#include "pavedem/io/analyze.hpp"
#include "pavedem/io/run.hpp"
#include "pavedem/io/signals.hpp"
#include "pavedem/io/scene.hpp"
#include "pavedem/io/sweep.hpp"

namespace pavedem::app {
extern const char* const kDefaultScene;
}

int main(int argc, char** argv) {
  CLI::App app{"pavedem: discrete element simulation of asphalt mixture compaction"};
  app.set_version_flag("--version", "pavedem " + pavedem::version_line());
  app.require_subcommand(1);

  std::string scene_path, out_dir, run_dir, checkpoint_every, sensor_stream;
  int threads = 0;
  std::vector<std::string> overrides;

  CLI::App* run = app.add_subcommand("run", "run a scene and write its run folder");
  run->add_option(
      "scene", scene_path,
      "scene file (TOML); none: the built-in default, a gyratory specimen with two sensors (examples/default.toml)");
  run->add_option("--out", out_dir, "run folder (default: runs/<scene name>)");
  run->add_option("--threads", threads, "OpenMP threads, 1 to 1024 (default: all cores)")->check(CLI::Range(1, 1024));
  bool overwrite = false;
  run->add_flag("--overwrite", overwrite,
                "the output folder may hold another run's results: pavedem's own files there are removed first");
  run->add_option("--set", overrides, "override a scene key, e.g. --set simulation.duration=0.5")->take_all();
  run->add_option("--checkpoint-every", checkpoint_every,
                  "write a checkpoint every so many simulated seconds (0.05) or wall minutes (10min)");

  run->add_option("--sensor-stream", sensor_stream,
                  "fuse live sensor rows from SRC: '-' standard input, a named pipe, or tcp:PORT (127.0.0.1 only); "
                  "the scene's [fusion] settings apply (defaults without one)");
  CLI::App* resume = app.add_subcommand("resume", "continue a run from the checkpoint in its run folder");
  resume->add_option("run_dir", run_dir, "run folder holding checkpoint.bin")->required();
  resume->add_option("--threads", threads, "OpenMP threads, 1 to 1024 (default: all cores)")
      ->check(CLI::Range(1, 1024));
  resume->add_option("--checkpoint-every", checkpoint_every, "as for run");
  resume->add_option("--sensor-stream", sensor_stream, "as for run: a live stream for a run with [fusion]");
  std::vector<std::string> resume_sets;
  resume
      ->add_option("--set", resume_sets,
                   "change a scene key from here on, e.g. --set interaction[0].restitution=0.8 (the run's own "
                   "--set values stay; what does not fit the saved state is refused)")
      ->take_all();
  pavedem::fusion::SyntheticOptions synth;
  std::string synth_in, synth_out;
  bool synth_no_omega = false;
  CLI::App* mklab = app.add_subcommand("make-lab-file",
                                       "a synthetic lab sensor file: a run's sensors.csv plus Gaussian noise (twin "
                                       "experiments of the fusion)");
  mklab->add_option("input", synth_in, "a run folder (its sensors.csv) or a sensor CSV")->required();
  mklab->add_option("--out", synth_out, "the lab file to write")->required();
  mklab->add_option("--angle-noise", synth.angle_noise_deg, "standard deviation of the angle noise, deg (0.1)")
      ->check(CLI::NonNegativeNumber);
  mklab->add_option("--omega-noise", synth.omega_noise_deg_s, "standard deviation of the rate noise, deg/s (1)")
      ->check(CLI::NonNegativeNumber);
  mklab->add_flag("--no-omega", synth_no_omega, "leave the angular velocity columns out");
  mklab->add_option("--seed", synth.seed, "seed of the noise (1)");

  CLI::App* check = app.add_subcommand("check", "validate a scene and print what would run");
  check->add_option("scene", scene_path, "scene file (TOML); none: the built-in default");
  check->add_option("--set", overrides, "override a scene key")->take_all();

  pavedem::io::AnalyzeOptions aopt;
  bool no_plots = false;
  CLI::App* analyze = app.add_subcommand("analyze", "compute the measures of docs/analysis.md, plots and report.html");
  analyze->add_option("run_dir", aopt.run_dir, "run folder to analyse");
  analyze->add_option("--sensor-file", aopt.sensor_file,
                      "lab sensor CSV (time,angle_x_deg,angle_y_deg,angle_z_deg,...)");
  analyze->add_option("--baseline", aopt.baseline,
                      "an unfused run of the same scene: the original model in the comparison of a fused run");
  analyze->add_option(
      "--stress-calibration", aopt.stress_calibration,
      "voltage-to-stress calibration (TOML, SmartRock study 2021 eq. 1; examples/sensors/) for a lab file with "
      "u_x, u_y, u_z columns");
  analyze->add_option("--rpm", aopt.rpm, "lab gyration speed, rev/min (default: from the run, else 30)")
      ->check(CLI::PositiveNumber);
  analyze->add_option("--out", aopt.out_dir,
                      "results folder (default: the run folder, or LAB_analysis beside the file)");
  analyze->add_option("--nini", aopt.n_ini, "N_initial for the volumetrics (8)")->check(CLI::PositiveNumber);
  analyze->add_option("--ndes", aopt.n_des, "N_design (100)")->check(CLI::PositiveNumber);
  analyze->add_option("--nmax", aopt.n_max, "N_maximum (160)")->check(CLI::PositiveNumber);
  analyze->add_flag("--no-plots", no_plots, "CSV and JSON only: no PNG plots or report.html");
  analyze
      ->add_option("--particles", aopt.particles,
                   "particle ids whose contact stress to compute at each snapshot (default: the sensors)")
      ->delimiter(',');

  // pavedem calibrate KIND: model constants fitted to a laboratory test (docs/calibration.md), one subcommand per
  // test.
  CLI::App* calibrate =
      app.add_subcommand("calibrate", "fit model constants to a laboratory test (docs/calibration.md)");
  calibrate->require_subcommand(1);
  pavedem::calibration::CalibrateModulusOptions copt;
  bool cal_no_plots = false;
  CLI::App* cal_modulus = calibrate->add_subcommand(
      "modulus", "Burger's E1, eta1, E2, eta2 from a dynamic-modulus test: master curve, shift factors, intervals");
  cal_modulus->add_option("data", copt.data, "CSV: temperature_c,frequency_hz,modulus_mpa,phase_angle_deg")->required();
  cal_modulus->add_option("--temperature", copt.temperature_c, "temperature of Burger's constants, C")->required();
  cal_modulus->add_option("--out", copt.out_dir, "output folder (burgers.json, burgers.toml, plots)")->required();
  cal_modulus->add_flag("--master-shifts", copt.fit.master_shifts,
                        "hold the master curve's shift factors in Burger's fit (default: fitted with it)");
  cal_modulus
      ->add_option("--modulus-tolerance", copt.fit.modulus_tolerance,
                   "Burger's model departs where |E*| is off by more than this fraction (0.1)")
      ->check(CLI::PositiveNumber);
  cal_modulus
      ->add_option("--phase-tolerance", copt.fit.phase_tolerance_deg,
                   "... or the phase angle by more than this, deg (5)")
      ->check(CLI::PositiveNumber);
  cal_modulus->add_option("--max-iterations", copt.fit.max_iterations, "per start of each fit (200)")
      ->check(CLI::Range(1, 100000));
  cal_modulus->add_flag("--no-plots", cal_no_plots, "JSON, TOML and CSV only: no PNG plots");

  pavedem::calibration::CalibrateCompactionOptions kopt;
  bool kal_no_plots = false;
  CLI::App* cal_compaction = calibrate->add_subcommand(
      "compaction",
      "scene keys fitted to a lab gyratory compaction curve: sensitivity study, then a bounded optimiser on Dask");
  cal_compaction->add_option("--lab", kopt.lab, "lab SGC file: CSV gyration,gmm_percent (or height_mm)[,weight]")
      ->required();
  cal_compaction->add_option("--scene", kopt.scene, "the gyratory scene whose keys are calibrated")->required();
  cal_compaction
      ->add_option("--param", kopt.params, "KEY=LO:HI: a scene key as --set takes it and its bounds (repeatable)")
      ->required()
      ->take_all();
  cal_compaction->add_option("--out", kopt.out_dir, "calibration folder (calibration.json, calibrated.toml, plots)")
      ->required();
  cal_compaction->add_option("--replicates", kopt.replicates, "runs per candidate, seeds 1..N (3)")
      ->check(CLI::Range(2, 1000));
  cal_compaction->add_option("--budget", kopt.budget, "the optimiser's evaluations after the sensitivity study (12)")
      ->check(CLI::Range(0, 10000));
  cal_compaction->add_option("--batch", kopt.batch, "candidates proposed and run together (default: workers, >= 2)")
      ->check(CLI::Range(1, 1000));
  cal_compaction->add_option("--method", kopt.method, "optimiser: tpe (Optuna's TPE, default) or random");
  cal_compaction->add_option("--optimiser-seed", kopt.optimiser_seed, "the optimiser's random seed (1)");
  cal_compaction
      ->add_option("--workers", kopt.workers, "worker processes of the local cluster (default: cores / threads)")
      ->check(CLI::Range(1, 4096));
  cal_compaction->add_option("--threads-per-case", kopt.threads_per_case, "pavedem run --threads of each run (1)")
      ->check(CLI::Range(1, 1024));
  cal_compaction
      ->add_option("--scheduler", kopt.scheduler, "a running Dask scheduler, tcp://HOST:PORT (default: local)")
      ->excludes("--workers");
  cal_compaction->add_flag("--store", kopt.store, "with --scheduler: the workers see DIR (a shared file system)");
  cal_compaction->add_option("--retries", kopt.retries, "reruns of a run whose worker died (2)")
      ->check(CLI::Range(0, 100));
  cal_compaction->add_option("--worker-pavedem", kopt.worker_pavedem,
                             "the pavedem binary on the workers (default: this one)");
  cal_compaction->add_flag("--no-plots", kal_no_plots, "no DIR/plots/*.png");

  pavedem::io::SweepOptions sweep_opt;
  bool sweep_no_plots = false;
  CLI::App* sweep =
      app.add_subcommand("sweep", "run a study's cases (a grid of scene keys x seeds) on Dask: sweep.csv");
  sweep->add_option("study", sweep_opt.study, "study file (TOML, docs/sweep.md)")->required();
  sweep->add_option("--out", sweep_opt.out_dir, "sweep folder (default: runs/<study name>)");
  sweep->add_option("--workers", sweep_opt.workers, "worker processes of the local cluster (default: cores / threads)")
      ->check(CLI::Range(1, 4096));
  sweep->add_option("--threads-per-case", sweep_opt.threads_per_case, "pavedem run --threads of each case (1)")
      ->check(CLI::Range(1, 1024));
  sweep
      ->add_option("--scheduler", sweep_opt.scheduler,
                   "a running Dask scheduler, tcp://HOST:PORT (default: a local cluster)")
      ->excludes("--workers");
  sweep->add_flag(
      "--store", sweep_opt.store,
      "with --scheduler: the workers see DIR (a shared file system) and make each case's whole folder there");
  sweep->add_option("--retries", sweep_opt.retries, "reruns of a case whose worker died (2)")
      ->check(CLI::Range(0, 100));
  sweep->add_option("--worker-pavedem", sweep_opt.worker_pavedem,
                    "the pavedem binary on the workers (default: this one)");
  sweep->add_flag("--rerun-changed", sweep_opt.rerun_changed,
                  "run again the cases that DIR/sweep.csv holds from another scene or pavedem version");
  sweep->add_flag("--no-plots", sweep_no_plots, "no DIR/plots/*.png");
  sweep->add_flag("--list", sweep_opt.list_only, "check the study and list its runs; run nothing");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  auto report = [](const pavedem::io::RunSummary& sum, const std::string& dir) {
    std::fputs(fmt::format("pavedem: {} particles, {} steps, {:.6g} s simulated in {:.3f} s ({:.3e} particle-steps/s); "
                           "results in {}\n",
                           sum.particles, sum.steps, sum.simulated_seconds, sum.wall_seconds,
                           sum.particle_steps_per_second, dir)
                   .c_str(),
               stderr);
  };
  try {
    pavedem::io::RunOptions opt;
    opt.threads = threads;
    if (!checkpoint_every.empty()) pavedem::io::parse_checkpoint_every(checkpoint_every, opt);
    // SIGINT/SIGTERM from here to the end: a run stops at its next step with a checkpoint, an analysis with its
    // plotting ended (both exit 4).
    const pavedem::io::StopSignals signals(true);
    if (cal_modulus->parsed()) {
      copt.plots = !cal_no_plots;
      copt.interrupted = [] { return pavedem::io::StopSignals::received() != 0; };
      const auto r = pavedem::calibration::calibrate_modulus_files(copt);
      for (const std::string& w : r.warnings) std::fprintf(stderr, "pavedem: warning: %s\n", w.c_str());
      std::fputs(pavedem::calibration::summary_lines(r.calibration).c_str(), stdout);
      std::fprintf(stderr, "pavedem: calibration in %s (%s)\n", copt.out_dir.c_str(),
                   fmt::format("{}", fmt::join(r.files, ", ")).c_str());
      return 0;
    }
    if (analyze->parsed()) {
      aopt.plots = !no_plots;
      aopt.interrupted = [] { return pavedem::io::StopSignals::received() != 0; };
      const pavedem::io::AnalyzeResult r = pavedem::io::analyze(aopt);
      for (const std::string& w : r.warnings) std::fprintf(stderr, "pavedem: warning: %s\n", w.c_str());
      std::fprintf(stderr, "pavedem: analysis in %s%s\n", r.out_dir.c_str(),
                   r.report_written ? " (open report.html)" : "");
      return 0;
    }
    // After every run, the analysis of docs/analysis.md and report.html; a failure there is a warning.
    auto analyze_run = [](const std::string& dir) {
      if (const int sig = pavedem::io::StopSignals::received())
        throw pavedem::InterruptedError(
            fmt::format("stopped by signal {} after the run, before its analysis; the run's "
                        "results in {} are whole: `pavedem analyze {}` makes the analysis",
                        sig, dir, dir));
      try {
        pavedem::io::AnalyzeOptions a;
        a.run_dir = dir;
        a.interrupted = [] { return pavedem::io::StopSignals::received() != 0; };
        const pavedem::io::AnalyzeResult r = pavedem::io::analyze(a);
        for (const std::string& w : r.warnings) std::fprintf(stderr, "pavedem: analysis warning: %s\n", w.c_str());
        std::fprintf(stderr, "pavedem: analysis in %s/analysis.json%s\n", dir.c_str(),
                     r.report_written ? fmt::format(", report in {}/report.html", dir).c_str() : "");
      } catch (const pavedem::InterruptedError&) {
        throw;
      } catch (const std::exception& e) {
        std::fprintf(stderr, "pavedem: analysis warning: %s\n", e.what());
      }
    };
    if (cal_compaction->parsed()) {
      kopt.plots = !kal_no_plots;
      return pavedem::calibration::calibrate_compaction(kopt);
    }
    if (sweep->parsed()) {
      sweep_opt.plots = !sweep_no_plots;
      return pavedem::io::run_sweep(sweep_opt);
    }
    if (mklab->parsed()) {
      synth.omega = !synth_no_omega;
      const std::string in = std::filesystem::is_directory(synth_in) ? synth_in + "/sensors.csv" : synth_in;
      const std::size_t rows = pavedem::fusion::make_lab_file(in, synth_out, synth);
      std::fprintf(stderr, "pavedem: %zu rows written to %s\n", rows, synth_out.c_str());
      return 0;
    }
    opt.sensor_stream = sensor_stream;
    if (resume->parsed()) {
      opt.resume_overrides = resume_sets;
      report(pavedem::io::resume_run(run_dir, opt), run_dir);
      analyze_run(run_dir);
      return 0;
    }
    const bool builtin = scene_path.empty();
    const std::string default_text = pavedem::app::kDefaultScene;
    pavedem::io::Scene scene = builtin ? pavedem::io::load_scene("built-in:default.toml", overrides, &default_text)
                                       : pavedem::io::load_scene(scene_path, overrides);
    if (check->parsed()) {
      std::fputs(pavedem::io::describe(scene).c_str(), stdout);
      std::puts("ok");
      return 0;
    }
    opt.overwrite = overwrite;
    opt.out_dir = out_dir.empty()
                      ? "runs/" + (builtin ? std::string("default") : std::filesystem::path(scene_path).stem().string())
                      : out_dir;
    if (builtin)
      std::fputs(fmt::format("pavedem: no scene given: running the built-in default (examples/default.toml), a "
                             "gyratory specimen with two sensors, into {}\n",
                             opt.out_dir)
                     .c_str(),
                 stderr);
    if (!sensor_stream.empty()) {
      pavedem::fusion::fuse_from_stream(scene.scenario.get(), sensor_stream,
                                        builtin ? "the built-in default" : scene_path, true);
    }
    report(pavedem::io::run_scene(scene, opt), opt.out_dir);
    if (scene.scenario)
      if (const std::string note = scene.scenario->results_note(opt.out_dir); !note.empty())
        std::fputs(fmt::format("pavedem: {}\n", note).c_str(), stderr);
    analyze_run(opt.out_dir);
    return 0;
  } catch (const pavedem::InputError& e) {
    std::fprintf(stderr, "pavedem: error: %s\n", e.what());
    return 2;
  } catch (const pavedem::InterruptedError& e) {
    std::fprintf(stderr, "pavedem: %s\n", e.what());
    return 4;
  } catch (const pavedem::calibration::FitError& e) {
    std::fprintf(stderr, "pavedem: fit failed: %s\n", e.what());
    return 5;
  } catch (const pavedem::SimulationError& e) {
    std::fprintf(stderr, "pavedem: simulation failed: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pavedem: error: %s\n", e.what());
    return 1;
  }
}
