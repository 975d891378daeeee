// The server side of observers (viewers) and of the control channel, on one TCP port. It runs
// on a thread of its own with its own io_context, so that the simulation never waits for an
// observer: after each step the run hands over a copy of the states only when the next
// snapshot is due and only if the observer thread is not holding the hand-over (try_lock);
// each observer has one slot per kind of frame, and a newer snapshot replaces one not yet
// written (latest state wins), so that a slow or frozen observer costs at most a few frames of
// memory and is simply sent fewer of them.
//
// A connection whose first byte is 'A' speaks the observer protocol (observer_format.hpp);
// any other is a control connection speaking lines of text (observer_control.hpp). Both are
// described in docs/protocol.md.
#pragma once

#include "agent_server.hpp"
#include "observer_control.hpp"
#include "observer_format.hpp"
#include "simulation_run.hpp"

#include <boost/asio.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace ascari {

struct ObserverOptions {
  std::string bind = "127.0.0.1";
  std::uint16_t port = 7451;
  std::string token;                   // empty: none required
  double rate = 30;                    // snapshots per second, at most, to each observer
  std::size_t max_connections = 64;    // observers and control connections together
  std::size_t max_events = 1000;       // message events per snapshot; more are only counted
  std::size_t max_hearing = 100000;    // who-hears-whom pairs per snapshot; more are left out
  double hearing_memory = 1;           // seconds of simulated time a sender's reach is shown after it sent
  bool events_kept_anyway = false;     // the run keeps every message event (--trace): never switch them off
  std::chrono::milliseconds handshake_timeout{5000};
  std::chrono::milliseconds linger{200};  // at the end, for observers to take the last frames
};

class ObserverServer final : public RunListener {
public:
  // Binds and listens at once (throws std::runtime_error when it cannot), then serves on its
  // own thread. `control` must outlive the server.
  ObserverServer(observer::World world, RunControl& control, const ObserverOptions& options, LogSink log);
  ~ObserverServer() override;
  ObserverServer(const ObserverServer&) = delete;
  ObserverServer& operator=(const ObserverServer&) = delete;

  std::uint16_t port() const { return port_; }

  // RunListener: on the run's thread, never blocking.
  void stepped(Engine& engine) override;
  void waiting(Engine& engine) override;
  // The run is over: every observer is sent the last state and an end frame, and given up to
  // `linger` to take them; then connections close.
  void finish(const Engine& engine, const std::string& reason, bool failed);

private:
  using Frame = std::shared_ptr<const std::vector<std::uint8_t>>;
  class Connection;
  // What the run hands over to the observer thread.
  struct Staged {
    bool fresh = false;
    std::uint64_t step = 0;
    double time = 0;
    std::vector<double> states, commands;
    std::vector<std::uint32_t> frozen;
    std::vector<MessageEvent> events;
    std::uint64_t events_omitted = 0;
    bool drawings_changed = false;
    observer::DrawingSet drawings;
    bool hearing_known = false;
    std::vector<observer::Hearing> hearing;
  };
  // Whom a sender could reach when it last sent (run thread).
  struct Reach {
    bool known = false;
    bool everyone = true;
    double time = 0;
    std::vector<std::uint32_t> receivers;
  };

  void note_clock(const Engine& engine);
  void note_reach(const Engine& engine);
  void keep_events(Engine& engine, bool keep);
  void start_watching(Engine& engine);  // the first events kept are the next step's
  void stage(const Engine& engine);  // with staging_mutex_ held
  void offer_stage(Engine& engine);
  // Observer thread:
  void accept();
  void tick();
  void publish_staged();
  void welcome(const std::shared_ptr<Connection>& c);
  void forget(const Connection* c);
  std::string status_line() const;

  RunControl* control_;
  ObserverOptions options_;
  LogSink log_;
  Frame world_frame_;

  boost::asio::io_context io_;
  boost::asio::ip::tcp::acceptor acceptor_;
  boost::asio::steady_timer ticker_;
  std::uint16_t port_ = 0;
  std::vector<std::shared_ptr<Connection>> connections_;
  Frame drawings_frame_;  // the latest, for observers that attach later
  observer::Snapshot snapshot_;
  std::deque<std::pair<std::chrono::steady_clock::time_point, double>> clock_samples_;  // for the measured RTF
  std::atomic<double> rtf_{0};
  std::atomic<int> unflushed_{0};  // observers that have not yet taken their end frame
  std::atomic<bool> end_offered_{false};
  bool ending_ = false;

  // Shared between the run and the observer thread.
  std::atomic<int> watchers_{0};
  std::atomic<bool> wanted_{true};
  std::atomic<std::uint64_t> step_{0};
  std::atomic<double> time_{0};
  std::mutex staging_mutex_;
  Staged staged_;
  Staged taken_;  // observer thread: the staged data being published

  // Run thread only.
  bool keeping_events_ = false;
  std::vector<MessageEvent> pending_events_;  // since the last snapshot
  std::uint64_t counted_events_ = 0;          // the run's events so far, at the last snapshot
  std::uint64_t drawings_revision_ = 0;
  std::vector<Reach> reach_;  // per agent

  std::thread thread_;  // last: it starts once everything above exists
};

}  // namespace ascari
