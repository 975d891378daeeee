#include "observer_server.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <istream>
#include <unordered_map>

namespace ascari {

namespace asio = boost::asio;
using asio::ip::tcp;
using Clock = std::chrono::steady_clock;

// One connection on the observer port. The first byte decides what it is: an observer ('A',
// the first byte of the frame magic) or a control connection (lines of text).
class ObserverServer::Connection : public std::enable_shared_from_this<Connection> {
public:
  Connection(ObserverServer& server, tcp::socket socket)
      : server_(server), socket_(std::move(socket)), handshake_(server.io_), frames_(observer::max_hello_payload),
        line_(max_line) {
    boost::system::error_code ec;
    const tcp::endpoint remote = socket_.remote_endpoint(ec);
    peer_ = ec ? std::string("unknown peer") : remote.address().to_string() + ":" + std::to_string(remote.port());
    socket_.set_option(tcp::no_delay(true), ec);
    authenticated_ = server.options_.token.empty();
  }

  void start() {
    handshake_.expires_after(server_.options_.handshake_timeout);
    handshake_.async_wait([self = shared_from_this()](const boost::system::error_code& ec) {
      if (!ec && self->mode_ == Mode::unknown) self->close("sent nothing within the handshake timeout");
      if (!ec && self->mode_ == Mode::observer) self->close("no hello within the handshake timeout");
    });
    socket_.async_receive(asio::buffer(in_.data(), 1), tcp::socket::message_peek,
                          [self = shared_from_this()](const boost::system::error_code& ec, std::size_t n) {
                            if (ec || n == 0) return self->close("");
                            if (self->in_[0] == 'A') {
                              self->mode_ = Mode::observer;
                              self->read_frames();
                            } else {
                              self->mode_ = Mode::control;
                              self->handshake_.cancel();
                              self->read_line();
                            }
                          });
  }

  bool observing() const { return mode_ == Mode::welcomed; }
  bool took_everything() const { return !writing_ && must_.empty() && !drawings_ && !snapshot_ && !end_; }
  std::string delivery() const {
    if (snapshots_dropped_ == 0) return fmt::format("sent all {} snapshots", snapshots_offered_);
    return fmt::format("sent {} of {} snapshots, each of the others replaced by a newer one before it could take it",
                       snapshots_offered_ - snapshots_dropped_, snapshots_offered_);
  }
  std::string who() const { return fmt::format("observer {} ({})", client_, peer_); }

  // Queues a frame: `must` frames (the world) in order, the others in their slot, replacing
  // one not yet written.
  enum class Slot { must, drawings, snapshot };
  void offer(const Frame& frame, Slot slot) {
    if (mode_ != Mode::welcomed) return;
    switch (slot) {
      case Slot::must: must_.push_back(frame); break;
      case Slot::drawings: drawings_ = frame; break;
      case Slot::snapshot:
        ++snapshots_offered_;
        if (snapshot_) ++snapshots_dropped_;  // not written yet: the newer one replaces it
        snapshot_ = frame;
        break;
    }
    write_next();
  }
  // The end frame goes out after everything queued before it, the last snapshot above all
  // (the protocol promises the last state, then end); then the connection closes. Queued as
  // a `must` frame it would overtake a snapshot waiting in its slot behind a write in flight,
  // and an observer that stops reading at the end would never see the run's last events.
  void end(const Frame& frame) {
    if (mode_ != Mode::welcomed) return;
    end_ = frame;
    ending_ = true;
    write_next();
  }

  void close(const std::string& reason) {
    if (mode_ == Mode::closed) return;
    const bool was_observer = mode_ == Mode::welcomed;
    mode_ = Mode::closed;
    boost::system::error_code ec;
    socket_.shutdown(tcp::socket::shutdown_both, ec);
    socket_.close(ec);
    handshake_.cancel();
    const std::string who = was_observer ? this->who() : "connection from " + peer_;
    if (!reason.empty()) server_.log_(who + ": " + reason + (was_observer ? "; " + delivery() : ""));
    else if (was_observer) server_.log_(who + (ending_ ? " took the last frames; " : " detached; ") + delivery());
    if (was_observer) server_.watchers_.fetch_sub(1);
    if (ending_ && was_observer) server_.unflushed_.fetch_sub(1);
    server_.forget(this);
  }

private:
  enum class Mode { unknown, observer, welcomed, refused, control, closed };
  static constexpr std::size_t max_line = 1024;

  void read_frames() {
    socket_.async_read_some(asio::buffer(in_), [self = shared_from_this()](const boost::system::error_code& ec, std::size_t n) {
      if (self->mode_ == Mode::closed) return;
      if (ec == asio::error::eof || ec == asio::error::connection_reset)
        return self->close(self->mode_ == Mode::observer ? "disconnected before its hello" : "");
      if (ec) return self->close("connection lost: " + ec.message());
      try {
        self->frames_.append(std::span<const std::uint8_t>(self->in_.data(), n));
        while (const auto frame = self->frames_.next()) self->on_frame(*frame);
      } catch (const observer::ProtocolError& e) {
        return self->close(std::string("protocol error: ") + e.what());
      }
      if (self->mode_ == Mode::observer || self->mode_ == Mode::welcomed) self->read_frames();
    });
  }

  void on_frame(const observer::FrameSplitter::Frame& frame) {
    if (mode_ != Mode::observer) throw observer::ProtocolError("an observer sends nothing after its hello");
    if (frame.header.type != observer::FrameType::hello)
      throw observer::ProtocolError(std::string("expected hello, got ") + observer::frame_type_name(frame.header.type));
    observer::Hello hello;
    wire::decode_payload(frame.payload, hello);
    if (!server_.options_.token.empty() && hello.token != server_.options_.token) {
      refuse(hello.token.empty() ? "this server requires a token" : "wrong token");
      return;
    }
    handshake_.cancel();
    mode_ = Mode::welcomed;
    client_ = hello.client.empty() ? "(unnamed)" : hello.client.substr(0, 80);
    server_.welcome(shared_from_this());
    server_.log_(fmt::format("observer {} ({}) attached", client_, peer_));
  }

  void refuse(const std::string& reason) {
    mode_ = Mode::refused;
    const std::vector<std::uint8_t> frame = observer::encode(observer::FrameType::refusal, 0, observer::Refusal{reason});
    reply_.assign(frame.begin(), frame.end());
    asio::async_write(socket_, asio::buffer(reply_), [self = shared_from_this(), reason](const boost::system::error_code&, std::size_t) {
      self->close("refused: " + reason);
    });
  }

  void write_next() {
    if (writing_ || mode_ != Mode::welcomed) return;
    Frame next;
    if (!must_.empty()) {
      next = std::move(must_.front());
      must_.pop_front();
    } else if (drawings_) {
      next = std::move(drawings_);
    } else if (snapshot_) {
      next = std::move(snapshot_);
    } else if (end_) {
      next = std::move(end_);
    } else {
      if (ending_) close("");
      return;
    }
    writing_ = true;
    asio::async_write(socket_, asio::buffer(*next), [self = shared_from_this(), next](const boost::system::error_code& ec, std::size_t) {
      self->writing_ = false;
      if (self->mode_ == Mode::closed) return;
      if (ec) return self->close(ec == asio::error::broken_pipe || ec == asio::error::connection_reset ? "" : "cannot send: " + ec.message());
      self->write_next();
    });
  }

  void read_line() {
    asio::async_read_until(socket_, line_, '\n', [self = shared_from_this()](const boost::system::error_code& ec, std::size_t) {
      if (self->mode_ == Mode::closed) return;
      if (ec == asio::error::not_found)
        return self->reply("error line longer than " + std::to_string(max_line) + " bytes", "a control line too long");
      if (ec) return self->close("");
      std::istream in(&self->line_);
      std::string line;
      std::getline(in, line);
      self->on_line(line);
    });
  }

  void on_line(const std::string& line) {
    if (line.rfind("token", 0) == 0 && (line.size() == 5 || line[5] == ' ')) {
      std::string given = line.size() > 6 ? line.substr(6) : "";
      while (!given.empty() && (given.back() == '\r' || given.back() == ' ')) given.pop_back();
      authenticated_ = server_.options_.token.empty() || given == server_.options_.token;
      return authenticated_ ? reply("ok " + server_.status_line()) : reply("error wrong token", "a wrong token");
    }
    if (!authenticated_) return reply("error this server requires a token: send 'token T' first");
    const std::optional<std::string> error = apply_control_command(*server_.control_, line);
    reply(error ? "error " + *error : "ok " + server_.status_line());
  }

  // One reply line; then the next command, or the end of the connection for `close_reason`.
  void reply(std::string text, std::string close_reason = {}) {
    reply_ = std::move(text) + "\n";
    asio::async_write(socket_, asio::buffer(reply_),
                      [self = shared_from_this(), close_reason](const boost::system::error_code& ec, std::size_t) {
                        if (self->mode_ == Mode::closed) return;
                        if (ec || !close_reason.empty()) return self->close(close_reason);
                        self->read_line();
                      });
  }

  ObserverServer& server_;
  tcp::socket socket_;
  asio::steady_timer handshake_;
  std::string peer_, client_;
  Mode mode_ = Mode::unknown;
  std::array<std::uint8_t, 4096> in_{};
  observer::FrameSplitter frames_;
  asio::streambuf line_;
  std::string reply_;
  bool authenticated_ = false;
  std::deque<Frame> must_;
  Frame drawings_, snapshot_;
  Frame end_;  // written last of all
  bool writing_ = false;
  bool ending_ = false;
  std::uint64_t snapshots_offered_ = 0, snapshots_dropped_ = 0;
};

ObserverServer::ObserverServer(observer::World world, RunControl& control, const ObserverOptions& options, LogSink log)
    : control_(&control), options_(options), log_(std::move(log)), acceptor_(io_), ticker_(io_) {
  world_frame_ = std::make_shared<const std::vector<std::uint8_t>>(observer::encode(observer::FrameType::world, 0, world));
  boost::system::error_code ec;
  const tcp::endpoint endpoint(asio::ip::make_address(options.bind, ec), options.port);
  if (ec) throw std::runtime_error("cannot listen for observers on '" + options.bind + "': " + ec.message());
  acceptor_.open(endpoint.protocol(), ec);
  if (!ec) acceptor_.set_option(tcp::acceptor::reuse_address(true), ec);
  if (!ec) acceptor_.bind(endpoint, ec);
  if (!ec) acceptor_.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot listen for observers on {}:{}: {}", options.bind, options.port, ec.message()));
  port_ = acceptor_.local_endpoint().port();
  accept();
  tick();
  thread_ = std::thread([this] { io_.run(); });
}

ObserverServer::~ObserverServer() {
  io_.stop();
  thread_.join();
  // The observer thread is gone: its connections can be looked at from here.
  for (const auto& c : connections_)
    if (c->observing() && !c->took_everything()) log_(c->who() + " did not take the last frames (frozen?); " + c->delivery());
}

// ---- the run's side ----------------------------------------------------------------------

void ObserverServer::note_clock(const Engine& engine) {
  step_.store(engine.database().step(), std::memory_order_relaxed);
  time_.store(engine.database().time(), std::memory_order_relaxed);
}

namespace {
std::uint64_t events_so_far(const Engine& engine) {
  const MessageStats& m = engine.message_stats();
  return m.sent + m.delivered + m.dropped;
}
}  // namespace

void ObserverServer::keep_events(Engine& engine, bool keep) {
  if (keep == keeping_events_) return;
  engine.keep_message_events(keep || options_.events_kept_anyway);
  keeping_events_ = keep;
}

void ObserverServer::stepped(Engine& engine) {
  note_clock(engine);
  if (watchers_.load(std::memory_order_relaxed) == 0) {
    if (keeping_events_) {
      keep_events(engine, false);
      pending_events_.clear();
    }
    return;
  }
  // Message events cost a little per message, so they are kept only while someone watches and
  // only up to a snapshot's worth: once max_events are in, the router stops keeping them until
  // the next snapshot is handed over, and the rest are only counted (from the run's totals).
  if (keeping_events_) {
    const std::vector<MessageEvent>& events = engine.message_events();
    const std::size_t room = options_.max_events - pending_events_.size();
    pending_events_.insert(pending_events_.end(), events.begin(), events.begin() + static_cast<std::ptrdiff_t>(std::min(room, events.size())));
    if (pending_events_.size() >= options_.max_events) keep_events(engine, false);
  }
  note_reach(engine);
  start_watching(engine);
  offer_stage(engine);
}

void ObserverServer::waiting(Engine& engine) {
  note_clock(engine);
  if (watchers_.load(std::memory_order_relaxed) == 0) return;
  start_watching(engine);
  offer_stage(engine);
}

void ObserverServer::start_watching(Engine& engine) {
  if (keeping_events_ || !pending_events_.empty()) return;  // watching already
  counted_events_ = events_so_far(engine);
  keep_events(engine, true);
}

void ObserverServer::offer_stage(Engine& engine) {
  if (!wanted_.load(std::memory_order_acquire)) return;
  std::unique_lock lock(staging_mutex_, std::try_to_lock);
  if (!lock.owns_lock()) return;  // the observer thread is taking the previous one: next time
  stage(engine);
  wanted_.store(false, std::memory_order_relaxed);
  keep_events(engine, true);
}

void ObserverServer::note_reach(const Engine& engine) {
  const FilterTable* filter = engine.router().filter();
  const StateDatabase& db = engine.database();
  // The router fills the filter in only after a control step.
  if (!filter || db.step() == 0 || (db.step() - 1) % engine.world().control_every != 0) return;
  reach_.resize(db.size());
  for (const AgentId sender : engine.router().senders()) {
    Reach& r = reach_[sender];
    r.known = true;
    r.time = db.time();
    r.everyone = filter->hears_everyone(sender);
    if (r.everyone) {
      r.receivers.clear();
    } else {
      const std::span<const AgentId> receivers = filter->receivers(sender);
      r.receivers.assign(receivers.begin(), receivers.end());
    }
  }
}

void ObserverServer::stage(const Engine& engine) {
  const StateDatabase& db = engine.database();
  Staged& s = staged_;
  s.step = db.step();
  s.time = db.time();
  s.states.clear();
  s.commands.clear();
  s.frozen.clear();
  for (std::size_t i = 0; i < db.size(); ++i) {
    const auto x = db.state(i), u = db.command(i);
    s.states.insert(s.states.end(), x.begin(), x.end());
    s.commands.insert(s.commands.end(), u.begin(), u.end());
    if (db.frozen(i)) s.frozen.push_back(static_cast<std::uint32_t>(i));
  }
  const std::uint64_t so_far = events_so_far(engine);
  if (!s.fresh) {
    s.events.clear();
    s.events_omitted = 0;
  }
  s.events.insert(s.events.end(), pending_events_.begin(), pending_events_.end());
  s.events_omitted += so_far - counted_events_ - pending_events_.size();
  counted_events_ = so_far;
  pending_events_.clear();
  s.hearing_known = engine.router().filter() != nullptr;
  std::size_t rows = 0, pairs = 0;
  for (std::size_t i = 0; i < reach_.size() && pairs < options_.max_hearing; ++i) {
    const Reach& r = reach_[i];
    if (!r.known || r.everyone || db.time() - r.time > options_.hearing_memory) continue;
    if (s.hearing.size() <= rows) s.hearing.emplace_back();
    s.hearing[rows].sender = static_cast<std::uint32_t>(i);
    s.hearing[rows++].receivers.assign(r.receivers.begin(), r.receivers.end());  // keeps its buffer from snapshot to snapshot
    pairs += r.receivers.size();
  }
  s.hearing.resize(rows);
  // Drawings only change inside a step, on the run's thread: reading them here is safe.
  std::uint64_t revision = 0;
  const std::size_t publishers = db.size() + engine.world_plugins().size();
  for (std::size_t i = 0; i < publishers; ++i)
    if (const Drawings* d = engine.drawings(i)) revision += d->revision();
  if (revision != drawings_revision_) {
    drawings_revision_ = revision;
    s.drawings_changed = true;
    s.drawings.layers.clear();
    for (std::size_t i = 0; i < publishers; ++i)
      if (const Drawings* drawings = engine.drawings(i))
        for (const Drawing& d : drawings->layers()) s.drawings.layers.push_back({static_cast<std::uint32_t>(i), d.name(), d.shapes()});
  }
  s.fresh = true;
}

void ObserverServer::finish(const Engine& engine, const std::string& reason, bool failed) {
  note_clock(engine);
  {
    std::lock_guard lock(staging_mutex_);
    if (watchers_.load() > 0) stage(engine);
  }
  asio::post(io_, [this, end = observer::End{reason, failed}] {
    ending_ = true;
    acceptor_.close();
    publish_staged();
    const Frame frame = std::make_shared<const std::vector<std::uint8_t>>(observer::encode(observer::FrameType::end, step_.load(), end));
    const auto connections = connections_;
    for (const auto& c : connections) {
      if (!c->observing()) {
        c->close("");
        continue;
      }
      unflushed_.fetch_add(1);
      c->end(frame);
    }
    end_offered_.store(true);
  });
  // Bounded: a frozen observer must not hold up the end of the run.
  const Clock::time_point until = Clock::now() + options_.linger;
  while ((!end_offered_.load() || unflushed_.load() > 0) && Clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
}

// ---- the observer thread -----------------------------------------------------------------

void ObserverServer::accept() {
  acceptor_.async_accept([this](const boost::system::error_code& ec, tcp::socket socket) {
    if (ec) return;  // closed at the end of the run
    if (connections_.size() >= options_.max_connections) {
      boost::system::error_code ignored;
      socket.close(ignored);
      log_(fmt::format("observer port: refused a connection, {} are open already", connections_.size()));
    } else {
      connections_.push_back(std::make_shared<Connection>(*this, std::move(socket)));
      connections_.back()->start();
    }
    accept();
  });
}

void ObserverServer::tick() {
  const Clock::time_point now = Clock::now();
  // The real-time factor over the last second: simulated time gone by over wall time.
  clock_samples_.emplace_back(now, time_.load(std::memory_order_relaxed));
  while (clock_samples_.size() > 2 && now - clock_samples_.front().first > std::chrono::seconds(1)) clock_samples_.pop_front();
  const double wall = std::chrono::duration<double>(now - clock_samples_.front().first).count();
  if (wall > 0.2) rtf_.store((clock_samples_.back().second - clock_samples_.front().second) / wall);
  publish_staged();
  if (watchers_.load() > 0) wanted_.store(true, std::memory_order_release);
  ticker_.expires_after(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / options_.rate)));
  ticker_.async_wait([this](const boost::system::error_code& ec) {
    if (!ec && !ending_) tick();
  });
}

void ObserverServer::publish_staged() {
  {
    std::lock_guard lock(staging_mutex_);
    if (!staged_.fresh) return;
    std::swap(staged_, taken_);
    staged_.fresh = false;
    staged_.drawings_changed = false;
  }
  Staged& t = taken_;
  if (t.drawings_changed) {
    drawings_frame_ = std::make_shared<const std::vector<std::uint8_t>>(observer::encode(observer::FrameType::drawings, t.step, t.drawings));
    for (const auto& c : connections_) c->offer(drawings_frame_, Connection::Slot::drawings);
  }
  observer::Snapshot& s = snapshot_;
  s.time = t.time;
  s.rtf = rtf_.load();
  s.speed = control_->speed();
  s.paused = control_->paused();
  s.observers = static_cast<std::uint32_t>(watchers_.load());
  s.states.swap(t.states);
  s.commands.swap(t.commands);
  s.frozen.swap(t.frozen);
  s.names.clear();
  s.events.clear();
  std::unordered_map<std::string_view, std::uint32_t> index;
  const auto name = [&](std::string_view text) {
    const auto [it, added] = index.try_emplace(text, static_cast<std::uint32_t>(s.names.size()));
    if (added) s.names.emplace_back(text);
    return it->second;
  };
  for (const MessageEvent& e : t.events)
    s.events.push_back({static_cast<observer::Event::Kind>(e.kind), e.sender, e.receiver, name(e.topic), e.stage,
                        e.kind == MessageEvent::Kind::dropped ? name(e.reason) : 0,
                        e.kind == MessageEvent::Kind::sent ? Reception::unknown : e.reception.distance(), e.reception.rssi});
  s.events_omitted = t.events_omitted;
  s.hearing_known = t.hearing_known;
  s.hearing.swap(t.hearing);
  const Frame frame = std::make_shared<const std::vector<std::uint8_t>>(observer::encode(observer::FrameType::snapshot, t.step, s));
  for (const auto& c : connections_) c->offer(frame, Connection::Slot::snapshot);
  // Hand the buffers back for reuse.
  s.states.swap(t.states);
  s.commands.swap(t.commands);
  s.frozen.swap(t.frozen);
  s.hearing.swap(t.hearing);
}

void ObserverServer::welcome(const std::shared_ptr<Connection>& c) {
  watchers_.fetch_add(1);
  wanted_.store(true, std::memory_order_release);
  c->offer(world_frame_, Connection::Slot::must);
  if (drawings_frame_) c->offer(drawings_frame_, Connection::Slot::drawings);
}

void ObserverServer::forget(const Connection* c) {
  connections_.erase(std::remove_if(connections_.begin(), connections_.end(), [c](const auto& p) { return p.get() == c; }),
                     connections_.end());
}

std::string ObserverServer::status_line() const {
  const char* state = control_->stop_requested() ? "stopping" : control_->paused() ? "paused" : "running";
  return fmt::format("step={} time={} state={} speed={} rtf={:.3f} observers={}", step_.load(), Value::format_number(time_.load()),
                     state, speed_text(control_->speed()), rtf_.load(), watchers_.load());
}

}  // namespace ascari
