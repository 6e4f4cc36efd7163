#include "pavedem/io/sweep.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include "pavedem/core/files.hpp"
#include "pavedem/core/types.hpp"
#include "pavedem/core/version.hpp"
#include "pavedem/io/signals.hpp"
#include "pavedem/io/study.hpp"

#ifndef PAVEDEM_PYTHON_DIR
#define PAVEDEM_PYTHON_DIR ""
#endif

namespace pavedem::io {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// The driver's exit code, or 1 when it did not exit normally; SIGINT/SIGTERM received here are passed on to it
/// (it stops the runs in flight, keeps the table and exits with 4).
int wait_for_driver(pid_t pid) {
  int forwarded = 0, status = 0;
  for (;;) {
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (r < 0 && errno != EINTR) return 1;
    if (StopSignals::count() > forwarded) {
      ::kill(pid, SIGINT);
      ++forwarded;
    }
    ::usleep(50000);
  }
  if (!WIFEXITED(status)) return forwarded ? 4 : 1;
  const int code = WEXITSTATUS(status);
  return code == 0 || code == 2 || code == 3 || code == 4 ? code : 1;
}

}  // namespace

int run_sweep(const SweepOptions& opt) {
  const Study study = read_study(opt.study);
  std::ifstream in(study.scene, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());

  json runs = json::array();
  for (const StudyCase& c : study.cases) {
    json values = json::object();
    for (std::size_t k = 0; k < study.keys.size(); ++k) values[study.keys[k]] = c.values[k];
    for (int seed = 1; seed <= study.replicates; ++seed) {
      std::vector<std::string> overrides = c.overrides();
      overrides.push_back(fmt::format("simulation.seed={}", seed));
      runs.push_back({{"case", c.id},
                      {"seed", seed},
                      {"values", values},
                      {"overrides", overrides},
                      {"hash", scene_hash(text, study.scene, overrides)}});
    }
  }
  if (opt.list_only) {
    for (const json& r : runs) {
      std::string set;
      for (const json& o : r["overrides"]) set += " --set " + o.get<std::string>();
      std::printf("%s seed %d  hash %s %s\n", r["case"].get<std::string>().c_str(), r["seed"].get<int>(),
                  r["hash"].get<std::string>().c_str(), set.c_str());
    }
    std::printf("%zu runs: %zu cases x %d seeds of %s\nok\n", runs.size(), study.cases.size(), study.replicates,
                study.scene.c_str());
    return 0;
  }

  const std::string stem = fs::path(opt.study).stem().string();
  const fs::path out =
      fs::absolute(opt.out_dir.empty() ? fs::path("runs") / stem : fs::path(opt.out_dir)).lexically_normal();
  std::error_code ec;
  fs::create_directories(out / "cases", ec);
  if (ec) throw InputError(fmt::format("cannot create the sweep folder {}: {}", out.string(), ec.message()));
  json plan = {{"study", fs::absolute(opt.study).lexically_normal().string()},
               {"scene", fs::absolute(study.scene).lexically_normal().string()},
               {"scene_text", text},
               {"keys", study.keys},
               {"replicates", study.replicates},
               {"runs", runs},
               {"out", out.string()},
               {"rerun_changed", opt.rerun_changed}};
  plan.update(runner_plan(opt.workers, opt.threads_per_case, opt.scheduler, opt.store, opt.retries, opt.worker_pavedem,
                          opt.plots));
  const std::string plan_path = (out / "sweep_plan.json").string();
  write_atomic(plan_path, plan.dump(2) + "\n");

  return run_python_driver("pavedem.sweep", plan_path);
}

json runner_plan(int workers, int threads_per_case, const std::string& scheduler, bool store, int retries,
                 const std::string& worker_pavedem, bool plots) {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  if (workers <= 0) workers = std::max(1, static_cast<int>(cores) / std::max(1, threads_per_case));
  return {{"pavedem", self.string()},
          {"worker_pavedem", worker_pavedem.empty() ? self.string() : worker_pavedem},
          {"pavedem_version", version_line()},
          {"workers", workers},
          {"threads_per_case", threads_per_case},
          {"scheduler", scheduler},
          {"store", store || scheduler.empty()},
          {"retries", retries},
          {"plots", plots}};
}

int run_python_driver(const std::string& module, const std::string& plan_path) {
  // Debian's /usr/bin/python3 (python3-distributed, python3-pandas), or $PAVEDEM_PYTHON; the package from this
  // build's source tree when it is there, else the installed one (scripts/install.sh).
  const char* env = std::getenv("PAVEDEM_PYTHON");
  const std::string python = env && *env ? env : "/usr/bin/python3";
  std::error_code ec;
  std::string pythonpath;
  if (const std::string dir = PAVEDEM_PYTHON_DIR;
      !dir.empty() && fs::exists(fs::path(dir) / "pavedem" / "sweep.py", ec)) {
    const char* old = std::getenv("PYTHONPATH");
    pythonpath = dir;
    if (old && *old) pythonpath.append(":").append(old);
  }
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(fmt::format("cannot start {}: {}", python, std::strerror(errno)));
  if (pid == 0) {
    // Its own process group, so that a Ctrl-C at the terminal reaches this process alone, which passes it on once;
    // and a SIGTERM if this process dies.
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(1);
    if (!pythonpath.empty()) ::setenv("PYTHONPATH", pythonpath.c_str(), 1);
    const char* argv[] = {python.c_str(), "-m", module.c_str(), plan_path.c_str(), nullptr};
    ::execv(python.c_str(), const_cast<char* const*>(argv));
    std::fprintf(stderr,
                 "pavedem: error: cannot run %s (%s needs Debian's python3 with python3-distributed "
                 "and python3-pandas, or $PAVEDEM_PYTHON): %s\n",
                 python.c_str(), module.c_str(), std::strerror(errno));
    ::_exit(1);
  }
  return wait_for_driver(pid);
}

}  // namespace pavedem::io
