#include "kdem/child_processes.hpp"

#include <fcntl.h>
#include <sched.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <thread>

#include "kdem/interrupt.hpp"

extern char** environ;

namespace kdem {

namespace {

using Clock = std::chrono::steady_clock;

std::string last_nonempty_line(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line)) {
    // A progress line ends in '\r' redraws; keep what follows the last one.
    const size_t cr = line.find_last_of('\r');
    if (cr != std::string::npos) line = line.substr(cr + 1);
    if (line.find_first_not_of(" \t") != std::string::npos) last = line;
  }
  return last;
}

// The environment of a child: this one's, with OMP_PROC_BIND=false.
std::vector<std::string> child_environment() {
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e)
    if (std::strncmp(*e, "OMP_PROC_BIND=", 14) != 0) env.emplace_back(*e);
  env.emplace_back("OMP_PROC_BIND=false");
  return env;
}

pid_t start_child(const ChildCommand& c, std::vector<std::string>& env) {
  if (c.argv.empty()) throw std::runtime_error("run_child_processes: a command without argv");
  // Everything the child needs is built before fork: between fork and exec only async-signal-safe calls.
  std::vector<char*> argv, envp;
  for (const std::string& a : c.argv) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  for (std::string& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);
  const int log = ::open(c.log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (log < 0) throw std::runtime_error("cannot open the log " + c.log_path + ": " + std::strerror(errno));
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(log);
    throw std::runtime_error(std::string("cannot start a child process: ") + std::strerror(errno));
  }
  if (pid == 0) {
    // A parent killed outright (SIGKILL) takes its cases with it rather than leaving them running.
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(130);
    ::dup2(log, STDOUT_FILENO);
    ::dup2(log, STDERR_FILENO);
    ::execve(argv[0], argv.data(), envp.data());
    const char msg[] = "run_child_processes: exec failed\n";
    [[maybe_unused]] const ssize_t w = ::write(STDERR_FILENO, msg, sizeof msg - 1);
    ::_exit(127);
  }
  ::close(log);
  return pid;
}

// SIGCHLD at its default disposition while the children run, and the caller's restored after, also
// when an error leaves early. With SIGCHLD ignored the kernel would reap the children itself and
// waitpid could not report them.
class DefaultSigchld {
 public:
  DefaultSigchld() {
    struct sigaction dfl {};
    dfl.sa_handler = SIG_DFL;
    sigemptyset(&dfl.sa_mask);
    ::sigaction(SIGCHLD, &dfl, &previous_);
  }
  ~DefaultSigchld() { ::sigaction(SIGCHLD, &previous_, nullptr); }
  DefaultSigchld(const DefaultSigchld&) = delete;
  DefaultSigchld& operator=(const DefaultSigchld&) = delete;

 private:
  struct sigaction previous_ {};
};

}  // namespace

std::vector<ChildOutcome> run_child_processes(const std::vector<ChildCommand>& commands, int at_once,
                                              const ChildCallbacks& on) {
  if (at_once < 1) at_once = 1;
  std::vector<ChildOutcome> out(commands.size());
  std::vector<std::string> env = child_environment();
  const DefaultSigchld default_sigchld;

  std::map<pid_t, std::pair<size_t, Clock::time_point>> running;
  size_t next = 0;
  bool stopping = false;
  Clock::time_point last_report = Clock::now(), last_signal = Clock::now();
  // Asks the running children to stop. Sent again every 2 s while they run: a child that got the
  // first one between fork and exec (its handler then only this process's copy) would miss it.
  const auto signal_running = [&]() {
    for (const auto& r : running) ::kill(r.first, SIGTERM);
    last_signal = Clock::now();
  };
  const auto finish = [&](pid_t pid, int status) {
    const auto [index, started] = running[pid];
    running.erase(pid);
    ChildOutcome& o = out[index];
    o.seconds = std::chrono::duration<double>(Clock::now() - started).count();
    o.last_line = last_nonempty_line(commands[index].log_path);
    if (WIFEXITED(status)) {
      o.exit_code = WEXITSTATUS(status);
    } else {
      const int sig = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
      o.exit_code = 128 + sig;
      o.last_line = "killed by signal " + std::to_string(sig) + (sig ? std::string(" (") + strsignal(sig) + ")" : "");
    }
    // Stopped by our SIGTERM before its handler was installed: an interrupt like the others.
    if (stopping && (o.exit_code == 128 + SIGTERM || o.exit_code == 128 + SIGINT)) o.exit_code = 130;
    if (on.exited) on.exited(index, o);
  };
  try {
    while (true) {
      if (!stopping && interrupt_requested()) {
        stopping = true;
        signal_running();
      } else if (stopping && std::chrono::duration<double>(Clock::now() - last_signal).count() >= 2.0) {
        signal_running();
      }
      while (!stopping && next < commands.size() && static_cast<int>(running.size()) < at_once) {
        const pid_t pid = start_child(commands[next], env);
        out[next].started = true;
        running[pid] = {next, Clock::now()};
        if (on.started) on.started(next);
        ++next;
      }
      if (running.empty()) break;
      // Only our own children are waited for (never -1: a caller's other children are its own).
      int status = 0;
      pid_t done = 0;
      for (const auto& r : running) {
        const pid_t w = ::waitpid(r.first, &status, WNOHANG);
        if (w == r.first || (w < 0 && errno == ECHILD)) {  // ECHILD: reaped elsewhere; its status is lost
          if (w < 0) status = 0xff00;                        // reads as exit status 255
          done = r.first;
          break;
        }
      }
      if (done != 0) {
        finish(done, status);
        continue;
      }
      if (on.running && std::chrono::duration<double>(Clock::now() - last_report).count() >= on.report_every) {
        last_report = Clock::now();
        for (const auto& r : running) on.running(r.second.first, last_nonempty_line(commands[r.second.first].log_path));
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  } catch (...) {
    // A child that cannot be started (or a callback that throws): the others are stopped and
    // reaped before the error goes on, so none runs on unwatched in a case folder.
    for (const auto& r : running) ::kill(r.first, SIGTERM);
    for (const auto& r : running) {
      int status = 0;
      while (::waitpid(r.first, &status, 0) < 0 && errno == EINTR) {
      }
    }
    throw;
  }
  return out;
}

std::string own_executable_path() {
  // Not the file it names (read_symlink): a child exec'd from /proc/self/exe runs this very image,
  // even after a rebuild has replaced the file, where the file's path would run the new build, or
  // fail while the linker writes it.
  if (!std::filesystem::exists("/proc/self/exe"))
    throw std::runtime_error("cannot find this program's image (/proc/self/exe): --jobs needs Linux's /proc");
  return "/proc/self/exe";
}

int usable_cores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (::sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

}  // namespace kdem
