// The raw lockstep ceiling: what the exchange of one control step costs with nothing but the
// sockets. One server thread and K client processes (fork) on 127.0.0.1, plain blocking POSIX
// TCP sockets with TCP_NODELAY, no Asio and no simulator. Each step the server writes one
// step_state frame to every client, each client reads it and answers one step_commands frame,
// and the server waits (epoll) for every answer before the next step. The frames are made by
// the real codec (wire::FrameEncoder), with what a unicycle carries: 3 states out, 2 commands
// back, so the bytes on the wire are those of ascari-server and ascari-agent. Both sides read
// a whole small frame with one recv: the floor of what the exchange costs in system calls.
// Usage: bench_lockstep_raw [seconds per K, default 3] [K,K,... default 1,10,30]
#include "frame_codec.hpp"

#include <fmt/format.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/epoll.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using namespace ascari;
using Clock = std::chrono::steady_clock;

[[noreturn]] void fail(const std::string& what) { throw std::runtime_error(what + ": " + std::strerror(errno)); }

void no_delay(int fd) {
  const int one = 1;
  if (setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one) != 0) fail("setsockopt TCP_NODELAY");
}

void write_all(int fd, std::span<const std::uint8_t> bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::send(fd, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail("send");
    done += static_cast<std::size_t>(n);
  }
}

// Reads whole frames from a blocking socket with as few recv calls as possible: one recv
// normally brings a whole small frame (header and payload), and whatever follows it is kept.
class FrameReader {
public:
  explicit FrameReader(int fd) : fd_(fd), buffer_(4096) {}

  // The next frame's header, its payload in payload(); false on a clean end of stream.
  bool next(wire::FrameHeader& h) {
    consume();
    if (!fill(wire::header_size)) return false;
    h = wire::decode_header(std::span<const std::uint8_t, wire::header_size>(buffer_.data() + begin_, wire::header_size),
                            wire::default_max_payload);
    const std::size_t size = wire::header_size + h.payload_size;
    if (!fill(size)) throw std::runtime_error("frame cut short");
    payload_ = std::span<const std::uint8_t>(buffer_.data() + begin_ + wire::header_size, h.payload_size);
    taken_ = size;
    return true;
  }
  std::span<const std::uint8_t> payload() const { return payload_; }

private:
  void consume() {
    begin_ += taken_;
    taken_ = 0;
    if (begin_ == end_) begin_ = end_ = 0;
  }
  // Until `size` bytes from begin_ are in the buffer; false on end of stream with none.
  bool fill(std::size_t size) {
    if (buffer_.size() - begin_ < size) {
      std::copy(buffer_.begin() + static_cast<std::ptrdiff_t>(begin_), buffer_.begin() + static_cast<std::ptrdiff_t>(end_), buffer_.begin());
      end_ -= begin_;
      begin_ = 0;
      if (buffer_.size() < size) buffer_.resize(size);
    }
    while (end_ - begin_ < size) {
      const ssize_t n = ::recv(fd_, buffer_.data() + end_, buffer_.size() - end_, 0);
      if (n < 0 && errno == EINTR) continue;
      if (n == 0 && end_ == begin_) return false;
      if (n <= 0) fail("recv");
      end_ += static_cast<std::size_t>(n);
    }
    return true;
  }

  int fd_;
  std::vector<std::uint8_t> buffer_;
  std::size_t begin_ = 0, end_ = 0, taken_ = 0;
  std::span<const std::uint8_t> payload_;
};

// The client process: answer every state frame with a command frame, until the server closes.
[[noreturn]] void client(std::uint16_t port, std::uint32_t id) {
  try {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    if (fd < 0) fail("socket");
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(port);
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) fail("connect");
    no_delay(fd);
    wire::FrameEncoder encoder;
    wire::StepState state;
    wire::StepCommands commands;
    commands.agents.emplace_back().agent = id;  // by field: the payloads may grow more members
    commands.agents[0].command = {0.0, 0.0};
    FrameReader reader(fd);
    wire::FrameHeader h;
    while (reader.next(h)) {
      wire::decode_payload(reader.payload(), state);
      commands.agents[0].command[0] = state.agents[0].state[0];  // something that depends on the state
      commands.agents[0].command[1] = state.time;
      write_all(fd, encoder.encode(wire::FrameType::step_commands, id, h.step, commands));
    }
    ::close(fd);
    std::_Exit(0);
  } catch (const std::exception& e) {
    fmt::print(stderr, "client {}: {}\n", id, e.what());
    std::_Exit(1);
  }
}

struct Result {
  std::uint64_t steps;
  double seconds;
  std::size_t state_frame_bytes;
  std::size_t command_frame_bytes;
};

Result measure(unsigned k, double seconds) {
  const int listener = ::socket(AF_INET, SOCK_STREAM, 0);
  if (listener < 0) fail("socket");
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = 0;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(listener, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) fail("bind");
  if (::listen(listener, static_cast<int>(k) + 8) != 0) fail("listen");
  socklen_t length = sizeof address;
  if (::getsockname(listener, reinterpret_cast<sockaddr*>(&address), &length) != 0) fail("getsockname");
  const std::uint16_t port = ntohs(address.sin_port);

  // Every client is forked before the first accept, so that none inherits another's socket.
  std::vector<pid_t> children;
  for (unsigned c = 0; c < k; ++c) {
    const pid_t pid = ::fork();
    if (pid < 0) fail("fork");
    if (pid == 0) {
      ::close(listener);
      client(port, c);
    }
    children.push_back(pid);
  }

  const int poller = ::epoll_create1(0);
  if (poller < 0) fail("epoll_create1");
  std::vector<int> clients(k);
  for (unsigned c = 0; c < k; ++c) {
    clients[c] = ::accept(listener, nullptr, nullptr);
    if (clients[c] < 0) fail("accept");
    no_delay(clients[c]);
    epoll_event event{};
    event.events = EPOLLIN;
    event.data.u32 = c;
    if (::epoll_ctl(poller, EPOLL_CTL_ADD, clients[c], &event) != 0) fail("epoll_ctl");
  }
  ::close(listener);

  wire::FrameEncoder encoder;
  wire::StepState state;
  state.agents.emplace_back().state = {1.0, 2.0, 0.5};
  std::vector<FrameReader> readers;
  for (int fd : clients) readers.emplace_back(fd);
  wire::StepCommands commands;
  std::vector<std::uint64_t> answered(k, 0);
  std::vector<epoll_event> events(k);
  Result result{0, 0, 0, 0};

  auto step = [&](std::uint64_t s) {
    state.time = static_cast<double>(s) * 0.001;
    for (unsigned c = 0; c < k; ++c) {
      state.agents[0].agent = c;
      state.agents[0].state[0] = static_cast<double>(s);
      const auto frame = encoder.encode(wire::FrameType::step_state, 0, s, state);
      result.state_frame_bytes = frame.size();
      write_all(clients[c], frame);
    }
    unsigned missing = k;
    while (missing > 0) {
      const int ready = ::epoll_wait(poller, events.data(), static_cast<int>(k), 5000);
      if (ready < 0 && errno == EINTR) continue;
      if (ready <= 0) fail("epoll_wait (no answer within 5 s)");
      for (int e = 0; e < ready; ++e) {
        const unsigned c = events[e].data.u32;
        wire::FrameHeader h;
        if (!readers[c].next(h)) throw std::runtime_error("a client closed its connection");
        if (h.type != wire::FrameType::step_commands || h.step != s || answered[c] == s + 1)
          throw std::runtime_error("unexpected frame from client " + std::to_string(c));
        wire::decode_payload(readers[c].payload(), commands);
        result.command_frame_bytes = wire::header_size + readers[c].payload().size();
        answered[c] = s + 1;
        --missing;
      }
    }
  };

  std::uint64_t s = 0;
  for (; s < 200; ++s) step(s);  // warm up
  const auto start = Clock::now();
  const std::uint64_t first = s;
  double elapsed = 0;
  while (elapsed < seconds) {
    for (int n = 0; n < 50; ++n) step(s++);
    elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  }
  result.steps = s - first;
  result.seconds = elapsed;

  for (int fd : clients) ::close(fd);
  ::close(poller);
  for (pid_t pid : children) {
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) throw std::runtime_error("a client process failed");
  }
  return result;
}

std::vector<unsigned> parse_ks(const char* text) {
  std::vector<unsigned> ks;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) ks.push_back(static_cast<unsigned>(std::stoul(item)));
  return ks;
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 3.0;
  const std::vector<unsigned> ks = argc > 2 ? parse_ks(argv[2]) : std::vector<unsigned>{1, 10, 30};
  try {
    for (unsigned k : ks) {
      const Result r = measure(k, seconds);
      const double rate = static_cast<double>(r.steps) / r.seconds;
      fmt::print("raw lockstep, K={}: {:.0f} steps/s ({:.1f} us per step; frames {} B out, {} B back)\n", k, rate, 1e6 / rate,
                 r.state_frame_bytes, r.command_frame_bytes);
      std::fflush(stdout);
    }
  } catch (const std::exception& e) {
    fmt::print(stderr, "bench_lockstep_raw: {}\n", e.what());
    return 1;
  }
}
