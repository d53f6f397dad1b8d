#include "process_pool.hpp"

#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <stdexcept>

namespace quadnav::app {

namespace {
struct Child {
  pid_t pid;
  int fd;
  int task;
  std::string data;
};

void writeAll(int fd, const std::string& s) {
  for (std::size_t off = 0; off < s.size();) {
    const ssize_t w = write(fd, s.data() + off, s.size() - off);
    if (w <= 0) break;
    off += static_cast<std::size_t>(w);
  }
}

Child start(int task, const std::function<std::string(int)>& work) {
  int p[2];
  if (pipe(p) != 0) throw std::runtime_error("pipe failed");
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = fork();
  if (pid < 0) {
    close(p[0]);
    close(p[1]);
    throw std::runtime_error("fork failed");
  }
  if (pid == 0) {
    close(p[0]);
    writeAll(p[1], work(task));
    close(p[1]);
    _exit(0);
  }
  close(p[1]);
  return {pid, p[0], task, {}};
}
}  // namespace

void runInChildren(const std::vector<int>& tasks, int jobs,
                   const std::function<std::string(int)>& work,
                   const std::function<void(const ChildOutcome&)>& done) {
  jobs = std::max(1, jobs);
  std::vector<Child> live;
  std::size_t next = 0;
  while (next < tasks.size() || !live.empty()) {
    while (next < tasks.size() && static_cast<int>(live.size()) < jobs)
      live.push_back(start(tasks[next++], work));
    // Read what the children write (so none blocks on a full pipe), then reap the finished.
    std::vector<pollfd> fds;
    for (const auto& c : live) fds.push_back({c.fd, POLLIN, 0});
    poll(fds.data(), fds.size(), 200);
    for (std::size_t k = 0; k < live.size();) {
      Child& c = live[k];
      bool eof = false;
      if (fds[k].revents & (POLLIN | POLLHUP | POLLERR)) {
        char buf[65536];
        const ssize_t n = read(c.fd, buf, sizeof buf);
        if (n > 0)
          c.data.append(buf, static_cast<std::size_t>(n));
        else
          eof = true;
      }
      if (!eof) {
        ++k;
        continue;
      }
      close(c.fd);
      int status = 0;
      waitpid(c.pid, &status, 0);
      ChildOutcome o;
      o.task = c.task;
      o.output = std::move(c.data);
      o.exited = WIFEXITED(status);
      o.exit_code = o.exited ? WEXITSTATUS(status) : 0;
      o.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
      live.erase(live.begin() + static_cast<std::ptrdiff_t>(k));
      fds.erase(fds.begin() + static_cast<std::ptrdiff_t>(k));
      done(o);
    }
  }
}

}  // namespace quadnav::app
