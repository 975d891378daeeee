#include "launcher.hpp"

#include "world.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <thread>

namespace ascari {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::atomic<int> pending_signal{0};
extern "C" void remember_signal(int signal) { pending_signal.store(signal); }

struct Child {
  std::string label;
  pid_t pid = -1;
  int output = -1;  // stdout and stderr, merged
  std::string partial;
  std::optional<int> status;
};

Child spawn(const std::string& label, const std::vector<std::string>& argv) {
  int pipe_fds[2];
  if (pipe2(pipe_fds, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    // Die with the launcher, whatever kills it.
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(1);
    dup2(pipe_fds[1], STDOUT_FILENO);
    dup2(pipe_fds[1], STDERR_FILENO);
    signal(SIGINT, SIG_IGN);  // Ctrl-C reaches the server through the launcher, in order
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    std::fprintf(stderr, "cannot start %s: %s\n", args[0], std::strerror(errno));
    _exit(127);
  }
  close(pipe_fds[1]);
  return {label, pid, pipe_fds[0], {}, std::nullopt};
}

void forward(Child& c, bool flush_all) {
  std::size_t start = 0;
  for (std::size_t nl; (nl = c.partial.find('\n', start)) != std::string::npos; start = nl + 1)
    std::cout << "[" << c.label << "] " << c.partial.substr(start, nl - start) << "\n";
  c.partial.erase(0, start);
  if (flush_all && !c.partial.empty()) {
    std::cout << "[" << c.label << "] " << c.partial << "\n";
    c.partial.clear();
  }
  std::cout.flush();
}

// Reads whatever the children wrote for up to `wait`, and reaps those that exited.
void pump(std::vector<Child>& children, std::chrono::milliseconds wait) {
  std::vector<pollfd> fds;
  for (const Child& c : children)
    if (c.output >= 0) fds.push_back({c.output, POLLIN, 0});
  if (!fds.empty()) {
    poll(fds.data(), fds.size(), static_cast<int>(wait.count()));
  } else {
    std::this_thread::sleep_for(wait);
  }
  char buffer[8192];
  for (Child& c : children) {
    if (c.output < 0) continue;
    for (const pollfd& f : fds)
      if (f.fd == c.output && (f.revents & (POLLIN | POLLHUP | POLLERR))) {
        const ssize_t n = read(c.output, buffer, sizeof buffer);
        if (n > 0) {
          c.partial.append(buffer, static_cast<std::size_t>(n));
          forward(c, false);
        } else {
          forward(c, true);
          close(c.output);
          c.output = -1;
        }
      }
  }
  for (Child& c : children) {
    if (c.status) continue;
    int status = 0;
    if (waitpid(c.pid, &status, WNOHANG) == c.pid) c.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
}

bool all_done(const std::vector<Child>& children) {
  for (const Child& c : children)
    if (!c.status || c.output >= 0) return false;
  return true;
}

std::string flag_value(const std::vector<std::string>& args, const std::string& flag) {
  for (std::size_t k = 0; k < args.size(); ++k) {
    if (args[k] == flag && k + 1 < args.size()) return args[k + 1];
    if (args[k].rfind(flag + "=", 0) == 0) return args[k].substr(flag.size() + 1);
  }
  return {};
}

void usage() {
  std::cout << "Usage: ascari-launch CONFIG [ascari-server flags...]\n\n"
               "Starts ascari-server on CONFIG and one ascari-agent per agent that runs in an agent process\n"
               "(PROCESS: process in the config, or --process-agents), forwards their output prefixed with\n"
               "[server] or [AGENT], and stops them all on exit or Ctrl-C. The exit status is the server's.\n";
}

}  // namespace

int launch_main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    usage();
    return args.empty() ? 2 : 0;
  }
  const std::string config = args[0];
  const std::vector<std::string> server_flags(args.begin() + 1, args.end());

  std::vector<std::string> agents;
  try {
    const WorldConfig world = load_world_file(config);
    const std::vector<bool> remote = process_agents(world, flag_value(server_flags, "--process-agents"));
    for (std::size_t i = 0; i < world.agents.size(); ++i)
      if (remote[i]) agents.push_back(world.agents[i].name);
  } catch (const ConfigError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "ascari-launch: --process-agents: " << e.what() << "\n";
    return 2;
  }

  const fs::path bin = fs::read_symlink("/proc/self/exe").parent_path();
  const fs::path port_file = fs::temp_directory_path() / ("ascari-launch-" + std::to_string(getpid()) + ".port");
  fs::remove(port_file);
  std::vector<std::string> server_argv = {(bin / "ascari-server").string(), config};
  server_argv.insert(server_argv.end(), server_flags.begin(), server_flags.end());
  if (flag_value(server_flags, "--port").empty()) server_argv.insert(server_argv.end(), {"--port", "0"});
  server_argv.insert(server_argv.end(), {"--port-file", port_file.string()});

  signal(SIGINT, remember_signal);
  signal(SIGTERM, remember_signal);
  std::vector<Child> children;
  children.push_back(spawn("server", server_argv));

  // The port file appears once the server listens; it is empty-or-missing until then.
  std::string port;
  while (port.empty() && !children[0].status) {
    pump(children, std::chrono::milliseconds(20));
    std::ifstream in(port_file);
    std::getline(in, port);
    if (pending_signal.load()) break;
  }
  fs::remove(port_file);
  const std::string bind = flag_value(server_flags, "--bind");
  const std::string host = bind.empty() || bind == "0.0.0.0" ? "127.0.0.1" : bind;
  const std::string token = flag_value(server_flags, "--token");
  if (!port.empty() && !pending_signal.load()) {
    for (const std::string& name : agents) {
      std::vector<std::string> agent_argv = {(bin / "ascari-agent").string(), config, "--agent", name, "--server", host + ":" + port};
      if (!token.empty()) agent_argv.insert(agent_argv.end(), {"--token", token});
      children.push_back(spawn(name, agent_argv));
    }
  }

  bool interrupted = false;
  std::optional<Clock::time_point> server_gone;
  while (!all_done(children)) {
    pump(children, std::chrono::milliseconds(100));
    if (const int s = pending_signal.exchange(0); s != 0 && !children[0].status) {
      interrupted = true;
      kill(children[0].pid, SIGINT);  // the server stops cleanly and tells its agents
    }
    if (children[0].status && !server_gone) server_gone = Clock::now();
    // Agents normally leave with the server; whatever is still there after 3 s is stopped.
    if (server_gone && Clock::now() - *server_gone > std::chrono::seconds(3))
      for (Child& c : children)
        if (!c.status) kill(c.pid, SIGKILL);
  }
  const int status = *children[0].status;
  for (std::size_t k = 1; k < children.size(); ++k)
    if (*children[k].status != 0) std::cout << "[launch] " << children[k].label << " exited with status " << *children[k].status << "\n";
  std::cout << "[launch] server exited with status " << status << (interrupted ? " (interrupted)" : "") << "\n";
  return status;
}

}  // namespace ascari
