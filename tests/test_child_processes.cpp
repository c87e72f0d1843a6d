// run_child_processes, which `kdem sweep --jobs N` runs its cases with: at most N at a time, each
// child's exit status and last log line reported, OMP_PROC_BIND=false in its environment, and on
// an interrupt no further child started.
#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include "kdem/child_processes.hpp"
#include "kdem/interrupt.hpp"

using namespace kdem;
namespace fs = std::filesystem;

namespace {

ChildCommand shell(const std::string& script, const fs::path& log) {
  return {{"/bin/sh", "-c", script}, log.string()};
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST_CASE("children run at most N at a time, with their exit status and last line", "[sweep][processes]") {
  const fs::path d = fresh_dir("kdem_child_processes");
  // Each child marks its start and end in a shared file; with 2 at a time, never 3 run at once.
  const fs::path trace = d / "trace";
  std::vector<ChildCommand> c;
  for (int i = 0; i < 5; ++i)
    c.push_back(shell("echo start >> " + trace.string() + "; sleep 0.3; echo end >> " + trace.string() +
                          "; printf 'progress\\rline %d\\n\\n' " + std::to_string(i) + "; exit " + std::to_string(i),
                      d / ("log" + std::to_string(i))));
  c.push_back(shell("echo \"bind=$OMP_PROC_BIND\"", d / "log_env"));
  InterruptGuard guard;
  clear_interrupt();
  std::vector<size_t> started, exited;
  ChildCallbacks on;
  on.started = [&](size_t i) { started.push_back(i); };
  on.exited = [&](size_t i, const ChildOutcome&) { exited.push_back(i); };
  int reports = 0;
  on.running = [&](size_t, const std::string&) { ++reports; };
  on.report_every = 0.1;
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<ChildOutcome> r = run_child_processes(c, 2, on);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  REQUIRE(r.size() == 6);
  for (int i = 0; i < 5; ++i) {
    CHECK(r[i].started);
    CHECK(r[i].exit_code == i);
    CHECK(r[i].last_line == "line " + std::to_string(i));  // after the last '\r', blank lines skipped
    CHECK(r[i].seconds >= 0.3);
  }
  CHECK(r[5].exit_code == 0);
  CHECK(r[5].last_line == "bind=false");
  CHECK(started == std::vector<size_t>{0, 1, 2, 3, 4, 5});  // in order
  CHECK(exited.size() == 6);
  std::ifstream in(trace);
  int running = 0, most = 0;
  for (std::string line; std::getline(in, line);) {
    running += line == "start" ? 1 : -1;
    most = std::max(most, running);
  }
  CHECK(most == 2);
  CHECK(seconds >= 0.9);  // 5 children of 0.3 s, 2 at a time: 3 rounds
  CHECK(reports > 0);     // the running ones were reported while they ran
  // A program that cannot be executed: status 127 and the reason in its log.
  const std::vector<ChildOutcome> bad =
      run_child_processes({{{"/nonexistent/kdem"}, (d / "log_bad").string()}}, 1);
  CHECK(bad[0].exit_code == 127);
  CHECK(bad[0].last_line.find("exec failed") != std::string::npos);
  // A child killed by a signal: 128 + the signal, and so named.
  const std::vector<ChildOutcome> killed =
      run_child_processes({shell("echo working; kill -KILL $$", d / "log_kill")}, 1);
  CHECK(killed[0].exit_code == 128 + 9);
  CHECK(killed[0].last_line.find("killed by signal 9") == 0);
  fs::remove_all(d);
}

TEST_CASE("an interrupt stops the running children and starts no more", "[sweep][processes]") {
  const fs::path d = fresh_dir("kdem_child_interrupt");
  InterruptGuard guard;
  clear_interrupt();
  // A child that exits 130 on SIGTERM, as kdem run does, and one that would run far longer. The
  // interrupt comes once the first says its trap is set (a loaded machine may take a while).
  std::vector<ChildCommand> c = {shell("sleep 30 & trap 'kill $!; exit 130' TERM; echo ready; wait", d / "a"),
                                 shell("sleep 30", d / "b")};
  size_t calls = 0;
  ChildCallbacks on;
  on.running = [&](size_t, const std::string& line) {
    if (line == "ready") request_interrupt();
  };
  on.report_every = 0.05;
  on.exited = [&](size_t, const ChildOutcome&) { ++calls; };
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<ChildOutcome> r = run_child_processes(c, 1, on);
  clear_interrupt();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  CHECK(r[0].started);
  CHECK(r[0].exit_code == 130);
  CHECK_FALSE(r[1].started);
  CHECK(calls == 1);
  CHECK(seconds < 20);
  fs::remove_all(d);
}
