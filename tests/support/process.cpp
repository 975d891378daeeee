#include "process.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>

extern char** environ;

namespace ascari::test {

Process::Process(const std::vector<std::string>& argv, const std::vector<std::string>& extra_env) {
  int out[2], err[2];
  if (pipe2(out, O_CLOEXEC) != 0 || pipe2(err, O_CLOEXEC) != 0) throw std::runtime_error("pipe failed");
  pid_ = fork();
  if (pid_ < 0) throw std::runtime_error("fork failed");
  if (pid_ == 0) {
    dup2(out[1], STDOUT_FILENO);
    dup2(err[1], STDERR_FILENO);
    for (const std::string& e : extra_env) putenv(const_cast<char*>(e.c_str()));
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  close(out[1]);
  close(err[1]);
  out_ = out[0];
  err_ = err[0];
}

Process::~Process() {
  if (!waited_ && !reaped_ && pid_ > 0) {
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
  }
  if (out_ >= 0) close(out_);
  if (err_ >= 0) close(err_);
}

void Process::send(int signal) const {
  if (!reaped_) kill(pid_, signal);
}

bool Process::running() {
  if (!reaped_ && !waited_ && waitpid(pid_, &status_, WNOHANG) == pid_) reaped_ = true;
  return !reaped_ && !waited_;
}

ProcessResult Process::wait(std::chrono::milliseconds deadline) {
  ProcessResult result;
  const auto until = std::chrono::steady_clock::now() + deadline;
  pollfd fds[2] = {{out_, POLLIN, 0}, {err_, POLLIN, 0}};
  int open_streams = 2;
  char buffer[65536];
  while (open_streams > 0) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - std::chrono::steady_clock::now()).count();
    if (left <= 0) {
      result.timed_out = true;
      send(SIGKILL);
      break;
    }
    if (poll(fds, 2, static_cast<int>(left)) < 0 && errno != EINTR) break;
    for (int k = 0; k < 2; ++k) {
      if (fds[k].fd < 0 || !(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const ssize_t n = read(fds[k].fd, buffer, sizeof buffer);
      if (n > 0) {
        (k == 0 ? result.out : result.err).append(buffer, static_cast<std::size_t>(n));
      } else {
        fds[k].fd = -1;
        --open_streams;
      }
    }
  }
  int status = status_;
  if (!reaped_) waitpid(pid_, &status, 0);
  waited_ = true;
  if (WIFEXITED(status)) result.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) result.signal = WTERMSIG(status);
  return result;
}

ProcessResult run(const std::vector<std::string>& argv, std::chrono::milliseconds deadline) {
  Process p(argv);
  return p.wait(deadline);
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string wait_for_port_file(const std::string& path, std::chrono::milliseconds deadline) {
  const auto until = std::chrono::steady_clock::now() + deadline;
  std::string port;
  while (port.empty() && std::chrono::steady_clock::now() < until) {
    std::ifstream in(path);
    std::getline(in, port);
    if (port.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return port;
}

ProcessResult run_with_agent_processes(const std::string& config, const std::vector<std::string>& server_flags,
                                       const std::vector<std::string>& processes) {
  static int count = 0;
  const std::string port_file = temp_path("agent-processes-port-" + std::to_string(++count));
  std::string all;
  for (const std::string& agents : processes) all += (all.empty() ? "" : ",") + agents;
  std::vector<std::string> argv = {ASCARI_BIN_DIR "/ascari-server", config, "--port", "0", "--port-file", port_file, "--process-agents", all};
  argv.insert(argv.end(), server_flags.begin(), server_flags.end());
  Process server(argv);
  const std::string port = wait_for_port_file(port_file);
  std::vector<std::unique_ptr<Process>> agent_processes;
  if (!port.empty())
    for (const std::string& agents : processes)
      agent_processes.push_back(
          std::make_unique<Process>(std::vector<std::string>{ASCARI_BIN_DIR "/ascari-agent", config, "--agent", agents, "--server", "127.0.0.1:" + port}));
  ProcessResult result = server.wait();
  for (auto& agent : agent_processes) {
    const ProcessResult r = agent->wait();
    if (r.exit_code != 0 && result.exit_code == 0) {
      result.exit_code = r.exit_code;
      result.err += "an agent process failed: " + r.err;
    }
  }
  return result;
}

namespace {

// A test process's files, removed when it ends unless a test failed (they may tell why). ctest
// runs every test in a process of its own: thousands of folders a run otherwise.
struct TestFolder {
  std::filesystem::path path = std::filesystem::temp_directory_path() / ("ascari-test-" + std::to_string(getpid()));
  pid_t owner = getpid();  // not a forked child's to remove
  TestFolder() {
    // A pid comes back: what an earlier process left here (a port file) must not be read as ours.
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~TestFolder() {
    std::error_code ignored;
    if (getpid() == owner && !::testing::UnitTest::GetInstance()->Failed()) std::filesystem::remove_all(path, ignored);
  }
};

}  // namespace

std::string temp_path(const std::string& name) {
  static const TestFolder folder;
  return (folder.path / name).string();
}

int free_udp_port() {
  const int s = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t size = sizeof a;
  getsockname(s, reinterpret_cast<sockaddr*>(&a), &size);
  close(s);
  return ntohs(a.sin_port);
}

}  // namespace ascari::test
