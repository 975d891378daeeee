// ascari-server processes that tests attach to: started with an observer port on a free port,
// and raw TCP peers that speak to that port as a test needs (a frozen reader, a forged frame,
// a line of the control channel).
#pragma once

#include "observer_format.hpp"
#include "process.hpp"

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace ascari::test {

std::string write_config(const std::string& name, const std::string& yaml);

class LiveServer {
public:
  // PROGRAM CONFIG --observer-port 0 --observer-port-file F ARGS..., once it listens; PROGRAM
  // is ascari-server, or ascari-launch for a world with agent processes.
  LiveServer(const std::string& config, const std::vector<std::string>& args, const std::string& program = "ascari-server");
  int port() const { return port_; }
  pid_t pid() const { return process_->pid(); }
  ProcessResult wait(std::chrono::milliseconds deadline = std::chrono::seconds(30)) { return process_->wait(deadline); }
  // One command of the control channel, and the reply line.
  std::string control(const std::string& command) const;
  // Asks `status` until `done(reply)` or the deadline; the last reply.
  std::string status_until(const std::function<bool(const std::string&)>& done, std::chrono::milliseconds deadline) const;
  long rss_kib() const;  // resident memory, from /proc

private:
  std::unique_ptr<Process> process_;
  int port_ = 0;
};

// A field of a status line: "step" of "ok step=12 ..." is 12.
std::uint64_t status_field(const std::string& reply, const std::string& key);

// A blocking TCP connection to 127.0.0.1:port.
class Peer {
public:
  explicit Peer(int port);
  ~Peer();
  Peer(const Peer&) = delete;
  Peer& operator=(const Peer&) = delete;
  void send(std::span<const std::uint8_t> bytes);
  void send(const std::string& text);
  std::string read_line(std::chrono::milliseconds deadline = std::chrono::seconds(5));
  // Bytes until `count` arrived, the server closed, or the deadline passed.
  std::vector<std::uint8_t> read(std::size_t count, std::chrono::milliseconds deadline);
  // What arrives first within the deadline (empty: nothing did); nullopt once the server has
  // closed the connection.
  std::optional<std::vector<std::uint8_t>> read_some(std::chrono::milliseconds deadline);
  // True once the server has closed the connection (within the deadline).
  bool closed(std::chrono::milliseconds deadline);
  void close();

private:
  int fd_ = -1;
};

std::vector<std::uint8_t> hello_frame(const std::string& token = "");

// An observer that takes every frame the server sends, one by one and in order, straight off
// its socket. The viewer's client announces a changed scene once per batch of bytes it reads,
// so when two snapshots arrive together a test listening to it sees only the second; here
// nothing is merged.
class FrameReader {
public:
  struct Frame {
    observer::FrameHeader header;
    std::vector<std::uint8_t> payload;
  };
  explicit FrameReader(int port, const std::string& token = "");
  // The next frame; nullopt when the server closed the connection first, or when no whole
  // frame came within the deadline.
  std::optional<Frame> next(std::chrono::milliseconds deadline);
  bool closed() const { return closed_; }

private:
  Peer peer_;
  observer::FrameSplitter frames_{observer::max_published_payload};
  bool closed_ = false;
};

}  // namespace ascari::test
