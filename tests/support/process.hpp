// Runs real executables from tests: spawn with arguments, capture stdout and stderr, wait
// with a deadline (a hung child is killed and reported, never left behind).
#pragma once

#include <chrono>
#include <string>
#include <sys/types.h>
#include <vector>

namespace ascari::test {

struct ProcessResult {
  int exit_code = -1;  // -1 when killed by a signal
  int signal = 0;
  bool timed_out = false;
  std::string out;
  std::string err;
};

class Process {
public:
  // Starts argv[0] (a path) with its output captured.
  explicit Process(const std::vector<std::string>& argv, const std::vector<std::string>& extra_env = {});
  ~Process();
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  pid_t pid() const { return pid_; }
  void send(int signal) const;
  // False once the child has exited (looked at without waiting); wait() still gives its output
  // and status.
  bool running();
  // Reads the output until the child exits or the deadline passes (then kills it).
  ProcessResult wait(std::chrono::milliseconds deadline = std::chrono::seconds(60));

private:
  pid_t pid_ = -1;
  int out_ = -1, err_ = -1;
  bool waited_ = false;
  bool reaped_ = false;  // by running(): the pid may be another process's by now
  int status_ = 0;
};

ProcessResult run(const std::vector<std::string>& argv, std::chrono::milliseconds deadline = std::chrono::seconds(60));

std::string read_file(const std::string& path);
// The port a server wrote to its --port-file (written whole), once it is there; empty when it
// is not there within `deadline`.
std::string wait_for_port_file(const std::string& path, std::chrono::milliseconds deadline = std::chrono::seconds(10));
// Runs ascari-server CONFIG with `server_flags` and the agents of `processes` in agent
// processes, one ascari-agent per entry (a comma-separated list of agents each), all to their
// end. The server's result; a failing agent process's exit status and errors when the server's
// was 0.
ProcessResult run_with_agent_processes(const std::string& config, const std::vector<std::string>& server_flags,
                                       const std::vector<std::string>& processes);
// A fresh path in a per-test-process folder, removed at the end unless a test failed.
std::string temp_path(const std::string& name);
// A loopback UDP port nobody uses right now (the kernel's choice, released at once), for a
// real agent's ADDRESS.
int free_udp_port();

}  // namespace ascari::test
