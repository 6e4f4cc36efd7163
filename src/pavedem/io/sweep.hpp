// `pavedem sweep STUDY.toml --out DIR` (docs/sweep.md): the study is read and checked here (io/study.hpp), its runs
// (case x seed, each with its scene hash) written to DIR/sweep_plan.json, and the Python driver
// (`python3 -m pavedem.sweep`, python/pavedem/sweep.py) runs them on Dask distributed, each as `pavedem run`, and
// writes DIR/sweep.csv. This process waits for the driver and hands it SIGINT/SIGTERM.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace pavedem::io {

struct SweepOptions {
  std::string study;           ///< the study file
  std::string out_dir;         ///< the sweep folder (default: runs/<study name>)
  int workers = 0;             ///< local cluster: worker processes (0: cores / threads_per_case)
  int threads_per_case = 1;    ///< `pavedem run --threads` of each case
  std::string scheduler;       ///< tcp://HOST:PORT of a running Dask scheduler; empty: a local cluster
  bool store = false;          ///< the workers see out_dir (a shared file system): case folders are made there
  int retries = 2;             ///< Dask retries of a case whose worker died or raised
  std::string worker_pavedem;  ///< the pavedem binary on the workers (default: this one)
  bool rerun_changed = false;  ///< rows of DIR/sweep.csv from another scene or pavedem version are run again
  bool plots = true;           ///< DIR/plots/*.png at the end
  bool list_only = false;      ///< check the study, print its runs, run nothing
};

/// Runs the sweep and returns the command's exit code: 0 every run done, 3 some failed (sweep.csv says why),
/// 4 stopped by a signal (sweep.csv holds the runs finished), 2 bad input, 1 any other error.
/// Throws InputError for a bad study file or option.
int run_sweep(const SweepOptions& opt);

}  // namespace pavedem::io

namespace pavedem::io {

/// Runs the Python driver `python3 -m MODULE PLAN` (Debian's /usr/bin/python3 or $PAVEDEM_PYTHON, the package
/// pavedem of this source tree while it is there, else the installed one) in a process group of its own, hands it
/// SIGINT/SIGTERM once, and returns its exit code (0, 2, 3 or 4; 1 for anything else).
int run_python_driver(const std::string& module, const std::string& plan_path);

/// The entries of a driver's plan that the Python package's Dask runner reads (pavedem.sweep.DaskRunner): this
/// binary (`pavedem`) and the workers' (`worker_pavedem`, empty: this one), the version line, the local cluster's
/// `workers` (0: cores / threads_per_case), `threads_per_case`, the `scheduler` (empty: a local cluster), `store`
/// (true with a local cluster), `retries` and `plots`.
nlohmann::json runner_plan(int workers, int threads_per_case, const std::string& scheduler, bool store, int retries,
                           const std::string& worker_pavedem, bool plots);

}  // namespace pavedem::io
