#pragma once
// Runs tasks in forked child processes, a bounded number at a time, and collects what each
// writes back (verify's one process per run: a crash or a time limit ends one run, not the batch).
#include <functional>
#include <string>
#include <vector>

namespace quadnav::app {

/// How one child ended.
struct ChildOutcome {
  int task = 0;
  std::string output;   ///< everything work(task) returned, read through a pipe
  bool exited = false;  ///< ended by _exit (true) or by a signal (false)
  int exit_code = 0;    ///< when exited
  int signal = 0;       ///< when not
};

/// For every task, forks a child that runs work(task) and writes its result to the parent, at
/// most `jobs` children at a time (≥ 1). `done` is called in the parent as each child ends, in
/// the order they end. work runs in the child only: it must not return by exception (the child
/// then ends by std::terminate, reported as a signal).
void runInChildren(const std::vector<int>& tasks, int jobs,
                   const std::function<std::string(int)>& work,
                   const std::function<void(const ChildOutcome&)>& done);

}  // namespace quadnav::app
