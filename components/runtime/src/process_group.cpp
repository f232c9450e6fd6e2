#include "swarmsight/runtime/process_group.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <thread>

#include <sys/prctl.h>
#include <sys/wait.h>

extern char** environ;

namespace swarmsight::runtime {

ProcessGroup::~ProcessGroup() { stop_all(std::chrono::seconds(2)); }

size_t ProcessGroup::spawn(const std::string& name, const std::vector<std::string>& argv,
                           const std::vector<std::string>& extra_env, const std::string& log_path) {
  if (argv.empty()) throw std::runtime_error("spawn '" + name + "': empty argv");
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  std::vector<std::string> env_store;
  for (char** e = environ; *e; ++e) env_store.emplace_back(*e);
  // A child that knows its launcher's pid stops itself when the launcher dies
  // without stopping it (SIGKILL, crash): see stop_with_parent().
  std::vector<std::string> env_add{"SWARMSIGHT_PARENT_PID=" + std::to_string(getpid())};
  env_add.insert(env_add.end(), extra_env.begin(), extra_env.end());
  for (const auto& e : env_add) {
    const auto key = e.substr(0, e.find('=') + 1);
    for (auto it = env_store.begin(); it != env_store.end();)
      it = it->rfind(key, 0) == 0 ? env_store.erase(it) : it + 1;
    env_store.push_back(e);
  }
  std::vector<char*> envp;
  for (auto& e : env_store) envp.push_back(e.data());
  envp.push_back(nullptr);

  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  if (!log_path.empty()) {
    posix_spawn_file_actions_addopen(&fa, 1, log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
  }
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  // Own process group: a Ctrl-C in the terminal reaches the launcher only, which
  // then stops the children in order. Children start with default signal masks,
  // except our own binary: it starts with SIGINT and SIGTERM blocked, so a stop
  // that arrives while it is still loading (0.2-0.5 s of dynamic linking and
  // static initialisers on a loaded host, before main() can block them) stays
  // pending until the command takes it with sigtimedwait and stops cleanly,
  // instead of killing it by the default action (issue 18,
  // ContainerShutdown.*). swarmsight's main() unblocks them again for every
  // command that does not wait for them (apps/main/src/cli_main.cpp).
  sigset_t mask;
  sigemptyset(&mask);
  if (std::filesystem::path(argv[0]).filename() == "swarmsight") {
    sigaddset(&mask, SIGINT);
    sigaddset(&mask, SIGTERM);
  }
  posix_spawnattr_setsigmask(&attr, &mask);
  sigset_t def;
  sigemptyset(&def);
  sigaddset(&def, SIGINT);
  sigaddset(&def, SIGTERM);
  posix_spawnattr_setsigdefault(&attr, &def);
  posix_spawnattr_setpgroup(&attr, 0);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, args[0], &fa, &attr, args.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&attr);
  if (rc != 0) throw std::runtime_error("spawn '" + name + "' (" + argv[0] + "): " + std::strerror(rc));
  children_.push_back(Child{name, pid, true, -1, 0, log_path});
  return children_.size() - 1;
}

std::vector<size_t> ProcessGroup::poll() {
  std::vector<size_t> ended;
  for (size_t i = 0; i < children_.size(); ++i) {
    auto& c = children_[i];
    if (!c.running) continue;
    int status = 0;
    const pid_t r = waitpid(c.pid, &status, WNOHANG);
    if (r == c.pid) {
      c.running = false;
      if (WIFEXITED(status)) c.exit_code = WEXITSTATUS(status);
      if (WIFSIGNALED(status)) c.term_signal = WTERMSIG(status);
      ended.push_back(i);
    } else if (r < 0 && errno == ECHILD) {
      c.running = false;
      ended.push_back(i);
    }
  }
  return ended;
}

size_t ProcessGroup::running_count() const {
  size_t n = 0;
  for (const auto& c : children_) n += c.running;
  return n;
}

bool ProcessGroup::wait_all(std::chrono::steady_clock::duration timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    poll();
    if (running_count() == 0) return true;
    if (std::chrono::steady_clock::now() >= deadline) return false;
    // Polling a child's exit: there is no condition to wait on without a
    // SIGCHLD handler, and 20 ms bounds the added shutdown latency.
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

void ProcessGroup::signal(size_t index, int sig) {
  auto& c = children_.at(index);
  if (c.running && c.pid > 0) ::kill(c.pid, sig);
}

void ProcessGroup::stop_all(std::chrono::steady_clock::duration grace) {
  poll();
  for (size_t i = 0; i < children_.size(); ++i) signal(i, SIGTERM);
  if (!wait_all(grace)) {
    for (size_t i = 0; i < children_.size(); ++i) signal(i, SIGKILL);
    wait_all(std::chrono::seconds(5));
  }
}

double resident_mib(pid_t pid, const char* field) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/status");
  std::string k;
  while (f >> k)
    if (k == field) {
      double kb = 0;
      f >> kb;
      return kb / 1024.0;
    }
  return 0.0;
}

std::chrono::steady_clock::duration stop_grace(int containers) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(3.0 + 0.25 * std::max(0, containers)));
}

std::string describe_end(const ProcessGroup::Child& c) {
  if (c.running) return "running";
  if (c.term_signal) return std::string("killed by signal ") + std::to_string(c.term_signal) + " (" + strsignal(c.term_signal) + ")";
  return "exit " + std::to_string(c.exit_code);
}

int clean_stale_shm() {
  // Fast DDS names its segments fastrtps_<hex> plus "_el"/"_mutex" companions,
  // port files fastrtps_port<N>, and data-sharing pools fast_datasharing_<guid>
  // (left behind by a process killed with SIGKILL); a file is stale when no process has it
  // open. Checking /proc/*/fd for every file is costly but this runs once at
  // the end of a launch.
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists("/dev/shm", ec)) return 0;
  std::vector<fs::path> candidates;
  for (const auto& e : fs::directory_iterator("/dev/shm", ec))
    for (const char* prefix : {"fastrtps_", "sem.fastrtps_", "fast_datasharing_", "sem.fast_datasharing_"})
      if (e.path().filename().string().rfind(prefix, 0) == 0) candidates.push_back(e.path());
  if (candidates.empty()) return 0;
  std::vector<std::string> open_files;
  for (const auto& p : fs::directory_iterator("/proc", ec)) {
    const auto name = p.path().filename().string();
    if (name.empty() || !std::isdigit(static_cast<unsigned char>(name[0]))) continue;
    std::error_code ec2;
    for (const auto& fd : fs::directory_iterator(p.path() / "fd", ec2)) {
      std::error_code ec3;
      const auto target = fs::read_symlink(fd.path(), ec3);
      if (!ec3) open_files.push_back(target.string());
    }
    std::error_code ec4;
    // Memory-mapped segments stay in use after their fd is closed.
    std::ifstream maps(p.path() / "maps");
    std::string line;
    while (std::getline(maps, line)) {
      const auto pos = line.find("/dev/shm/");
      if (pos != std::string::npos) open_files.push_back(line.substr(pos));
    }
  }
  int removed = 0;
  for (const auto& c : candidates) {
    bool in_use = false;
    for (const auto& o : open_files)
      if (o.rfind(c.string(), 0) == 0) in_use = true;
    if (!in_use && fs::remove(c, ec)) ++removed;
  }
  return removed;
}

bool stop_with_parent() {
  const char* env = std::getenv("SWARMSIGHT_PARENT_PID");
  if (!env || !*env) return true;
  char* end = nullptr;
  const long parent = std::strtol(env, &end, 10);
  if (end == env || parent <= 1) return true;
  // SIGTERM is the normal stop signal: the container stops cleanly.
  prctl(PR_SET_PDEATHSIG, SIGTERM);
  // The parent may have died before prctl: then it is not our parent any more.
  return getppid() == static_cast<pid_t>(parent);
}

}  // namespace swarmsight::runtime
