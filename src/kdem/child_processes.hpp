#pragma once
// Several commands run as child processes, a bounded number at a time: how `kdem sweep --jobs N`
// runs its cases side by side. A small hopper scales poorly over threads (1.45x from 1 to 2 on this
// project's VM, docs/performance.md), so N cases at one thread each finish sooner than one case
// after another on N threads, with the same bits (a hopper run does not depend on its thread count).
#include <functional>
#include <string>
#include <vector>

namespace kdem {

struct ChildCommand {
  std::vector<std::string> argv;  // argv[0]: the executable's path
  std::string log_path;           // stdout and stderr, appended
};

struct ChildOutcome {
  bool started = false;
  int exit_code = -1;     // the child's exit status; 128 + n for a child killed by signal n
  std::string last_line;  // the log's last non-empty line (a failed run's message)
  double seconds = 0.0;
};

// What the caller hears while the children run; any may be empty. `running` is called every
// report_every seconds for each running child, with its log's last line (its progress line).
struct ChildCallbacks {
  std::function<void(size_t)> started;
  std::function<void(size_t, const ChildOutcome&)> exited;
  std::function<void(size_t, const std::string&)> running;
  double report_every = 60.0;
};

// Runs the commands in order, at most `at_once` at a time. The children run with
// OMP_PROC_BIND=false: bound, each one-thread child would sit on the first core. On Ctrl-C or
// SIGTERM (an InterruptGuard must be installed; the flag is polled) the running children are sent
// SIGTERM (again every 2 s while they run), which they handle as an interrupt (a checkpoint, exit
// status 130; one killed by it before its handler was set also counts as 130), no further command
// starts, and the call returns when the running ones have exited. A child killed by a signal
// reports 128 + the signal and "killed by signal N" as its last line. If this process dies, its
// children get SIGTERM (PR_SET_PDEATHSIG). The callbacks get the command's
// index. Throws std::runtime_error when a child cannot be started (fork fails or the log cannot be
// opened).
std::vector<ChildOutcome> run_child_processes(const std::vector<ChildCommand>& commands, int at_once,
                                              const ChildCallbacks& callbacks = {});

// A path that runs this program's own image in a child (/proc/self/exe, which stays this build
// even when the file is rebuilt meanwhile). Throws std::runtime_error without /proc.
std::string own_executable_path();

// The cores this process may run on (its affinity mask, which a batch system or taskset narrows;
// std::thread::hardware_concurrency counts the whole machine).
int usable_cores();

}  // namespace kdem
