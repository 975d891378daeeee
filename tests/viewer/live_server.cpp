#include "live_server.hpp"

#include "observer_format.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <thread>

namespace ascari::test {

using Clock = std::chrono::steady_clock;

std::string write_config(const std::string& name, const std::string& yaml) {
  const std::string path = temp_path(name);
  std::ofstream(path) << yaml;
  return path;
}

LiveServer::LiveServer(const std::string& config, const std::vector<std::string>& args, const std::string& program) {
  static int counter = 0;
  const std::string port_file = temp_path("observer-port-" + std::to_string(++counter));
  std::filesystem::remove(port_file);  // the folder may be left from an earlier process of the same pid
  std::vector<std::string> argv = {ASCARI_BIN_DIR "/" + program, config, "--observer-port", "0", "--observer-port-file", port_file};
  argv.insert(argv.end(), args.begin(), args.end());
  process_ = std::make_unique<Process>(argv);
  // Loading the world and its plugins takes a few seconds of a busy machine: wait for the port
  // as long as the server is starting, and no longer once it has given up.
  const auto give_up = Clock::now() + std::chrono::seconds(30);
  while (port_ == 0 && process_->running() && Clock::now() < give_up) {
    std::ifstream(port_file) >> port_;
    if (port_ == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (port_ == 0) std::ifstream(port_file) >> port_;  // written just before it ended
  if (port_ == 0) throw std::runtime_error("the server wrote no observer port file: " + process_->wait(std::chrono::seconds(1)).err);
}

std::string LiveServer::control(const std::string& command) const {
  Peer p(port_);
  p.send(command + "\n");
  return p.read_line();
}

std::string LiveServer::status_until(const std::function<bool(const std::string&)>& done, std::chrono::milliseconds deadline) const {
  const auto until = Clock::now() + deadline;
  Peer p(port_);
  std::string reply;
  do {
    p.send(std::string("status\n"));
    reply = p.read_line();
    if (done(reply)) return reply;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  } while (Clock::now() < until);
  return reply;
}

long LiveServer::rss_kib() const {
  std::ifstream in("/proc/" + std::to_string(pid()) + "/status");
  std::string key;
  long value = 0;
  while (in >> key)
    if (key == "VmRSS:" && in >> value) return value;
  return 0;
}

std::uint64_t status_field(const std::string& reply, const std::string& key) {
  const std::size_t at = reply.find(" " + key + "=");
  if (at == std::string::npos) return ~0ull;
  return std::stoull(reply.substr(at + key.size() + 2));
}

Peer::Peer(int port) {
  fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) throw std::runtime_error("cannot connect to the observer port");
}

Peer::~Peer() { close(); }

void Peer::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

void Peer::send(std::span<const std::uint8_t> bytes) {
  // MSG_NOSIGNAL: a test writing to a connection the server closed gets an error, not SIGPIPE.
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::send(fd_, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
    if (n <= 0) return;
    done += static_cast<std::size_t>(n);
  }
}

void Peer::send(const std::string& text) { send(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text.data()), text.size())); }

std::vector<std::uint8_t> Peer::read(std::size_t count, std::chrono::milliseconds deadline) {
  std::vector<std::uint8_t> out;
  const auto until = Clock::now() + deadline;
  std::uint8_t buffer[65536];
  while (out.size() < count) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now()).count();
    pollfd f{fd_, POLLIN, 0};
    if (left <= 0 || ::poll(&f, 1, static_cast<int>(left)) <= 0) break;
    const ssize_t n = ::recv(fd_, buffer, std::min(sizeof buffer, count - out.size()), 0);
    if (n <= 0) break;
    out.insert(out.end(), buffer, buffer + n);
  }
  return out;
}

std::string Peer::read_line(std::chrono::milliseconds deadline) {
  std::string line;
  const auto until = Clock::now() + deadline;
  while (Clock::now() < until) {
    const std::vector<std::uint8_t> c = read(1, std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now()));
    if (c.empty()) break;
    if (c[0] == '\n') return line;
    line += static_cast<char>(c[0]);
  }
  return line;
}

std::optional<std::vector<std::uint8_t>> Peer::read_some(std::chrono::milliseconds deadline) {
  pollfd f{fd_, POLLIN, 0};
  if (::poll(&f, 1, static_cast<int>(std::max<long>(deadline.count(), 0))) <= 0) return std::vector<std::uint8_t>{};
  std::vector<std::uint8_t> bytes(65536);
  const ssize_t n = ::recv(fd_, bytes.data(), bytes.size(), 0);
  if (n <= 0) return std::nullopt;
  bytes.resize(static_cast<std::size_t>(n));
  return bytes;
}

bool Peer::closed(std::chrono::milliseconds deadline) {
  const auto until = Clock::now() + deadline;
  std::uint8_t buffer[65536];
  while (Clock::now() < until) {
    pollfd f{fd_, POLLIN, 0};
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now()).count();
    if (::poll(&f, 1, static_cast<int>(std::max<long>(left, 0))) <= 0) continue;
    if (::recv(fd_, buffer, sizeof buffer, 0) <= 0) return true;
  }
  return false;
}

std::vector<std::uint8_t> hello_frame(const std::string& token) {
  return observer::encode(observer::FrameType::hello, 0, observer::Hello{"test", token});
}

FrameReader::FrameReader(int port, const std::string& token) : peer_(port) { peer_.send(hello_frame(token)); }

std::optional<FrameReader::Frame> FrameReader::next(std::chrono::milliseconds deadline) {
  const auto until = Clock::now() + deadline;
  for (;;) {
    if (const auto frame = frames_.next()) return Frame{frame->header, {frame->payload.begin(), frame->payload.end()}};
    if (closed_) return std::nullopt;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now());
    if (left.count() <= 0) return std::nullopt;
    const std::optional<std::vector<std::uint8_t>> bytes = peer_.read_some(left);
    if (!bytes) closed_ = true;
    else frames_.append(*bytes);
  }
}

}  // namespace ascari::test
