// Child processes: a program run with its output collected, and the Python scripts embedded in the binary (the
// plots of `pavedem analyze` and `pavedem calibrate`) run by Debian's python3 or the interpreter $PAVEDEM_PYTHON
// names.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace pavedem {

/// What run_child returns when `interrupted` said so (the child was ended first).
inline constexpr int kChildInterrupted = -1000;

/// Runs `args` (argv, the program first, by its path) with its standard output and error into `log`; its exit
/// status, or -1 when it could not start or did not exit normally, or kChildInterrupted after `interrupted`
/// returned true (it is asked every 0.2 s at most; the child then gets SIGTERM).
int run_child(const std::vector<std::string>& args, std::string& log, const std::function<bool()>& interrupted = {});

/// The interpreter of the embedded scripts: $PAVEDEM_PYTHON when set and not empty, else /usr/bin/python3
/// (Debian's, which sees python3-matplotlib and numpy).
std::string python_interpreter();

struct ScriptRun {
  int status = -1;     ///< run_child's result: 0 success, kChildInterrupted, else a failure
  std::string log;     ///< its standard output and error
  std::string python;  ///< the interpreter that ran it
};

/// Writes `script` to `path` (atomically), runs it as `python path args...` and removes it again.
ScriptRun run_python_script(const std::string& script, const std::string& path, const std::vector<std::string>& args,
                            const std::function<bool()>& interrupted = {});

}  // namespace pavedem
