#include "real_agent.hpp"

#include "control_law_host.hpp"
#include "direct_link.hpp"
#include "integration.hpp"
#include "mailbox.hpp"
#include "serial_agent_io.hpp"

#include <charconv>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <thread>

namespace ascari {

namespace {

using Clock = std::chrono::steady_clock;

// What the control law drives: a state to read at each control step, commands to apply until
// the next one.
class Robot {
public:
  virtual ~Robot() = default;
  virtual void read(std::span<double> state) = 0;
  virtual void drive(std::span<const double> command) = 0;
};

// No hardware: the behaviour's dynamics, integrated at TIME_STEP over each control period.
class EmulatedRobot final : public Robot {
public:
  EmulatedRobot(const WorldConfig& world, const AgentConfig& agent, PluginLoader& plugins)
      : world_(world), dynamics_(agent.behavior, world.integrator), state_(agent.initial) {
    std::vector<std::shared_ptr<const BehaviorModel>> models;
    for (const BehaviorConfig& b : world.behaviors) models.push_back(std::make_shared<const BehaviorModel>(b, world, plugins));
    workspace_ = std::make_unique<Workspace>(models);
  }
  void read(std::span<double> state) override { std::copy(state_.begin(), state_.end(), state.begin()); }
  void drive(std::span<const double> command) override {
    for (std::uint64_t k = 0; k < world_.control_every; ++k) {
      dynamics_.advance(t_, world_.time_step, state_, command, *workspace_);
      t_ += world_.time_step;
    }
  }

private:
  const WorldConfig& world_;
  IntegratedDynamics dynamics_;
  std::vector<double> state_;
  std::unique_ptr<Workspace> workspace_;
  double t_ = 0;
};

// ROBOT: the firmware over a serial port; odometry in, velocities or accelerations out.
class SerialDrive final : public Robot {
public:
  SerialDrive(const WorldConfig& world, const AgentConfig& agent)
      : robot_(robot_config(world, agent)), actuator_(world.behaviors[agent.behavior].commands),
        sensor_(world.behaviors[agent.behavior].states) {
    const std::vector<double>& x = agent.initial;
    const std::vector<std::string>& names = world.behaviors[agent.behavior].states;
    auto initial = [&](const char* name) {
      const auto it = std::find(names.begin(), names.end(), name);
      return it == names.end() ? 0.0 : x[static_cast<std::size_t>(it - names.begin())];
    };
    // Odometry starts from the INITIAL pose, so that the robot's states mean the same as in simulation.
    robot_.set_pose(initial("x"), initial("y"), initial("theta"));
    // Frames in flight may predate the pose: the first one after the acknowledgement does not.
    robot_.next_odometry();
    robot_.enable();
  }
  ~SerialDrive() override {
    try {
      robot_.stop();
    } catch (...) {
      // The link is gone: the firmware's watchdog stops the motors.
    }
  }
  void read(std::span<double> state) override { sensor_.read(robot_.odometry(), state); }
  void drive(std::span<const double> command) override { actuator_.send(robot_, command); }

private:
  static SerialRobotConfig robot_config(const WorldConfig& world, const AgentConfig& agent) {
    const Parameters& p = *agent.robot;
    SerialRobotConfig c;
    c.command_horizon = world.control_period();
    const std::map<std::string, double SerialRobotConfig::*> numbers = {
        {"wheel_base", &SerialRobotConfig::wheel_base},
        {"max_wheel_speed", &SerialRobotConfig::max_wheel_speed},
        {"max_linear_speed", &SerialRobotConfig::max_linear_speed},
        {"max_angular_speed", &SerialRobotConfig::max_angular_speed},
        {"max_linear_acceleration", &SerialRobotConfig::max_linear_acceleration},
        {"max_angular_acceleration", &SerialRobotConfig::max_angular_acceleration},
        {"command_horizon", &SerialRobotConfig::command_horizon}};
    for (const std::string& key : p.keys()) {
      const Value& v = *p.find(key);
      if (key == "serial") {
        c.serial = v.as<std::string>();
      } else if (key == "baud") {
        c.baud = v.as<unsigned>();
      } else if (key == "frame_timeout") {
        c.frame_timeout = std::chrono::milliseconds(std::llround(v.as<double>() * 1000));
      } else if (const auto it = numbers.find(key); it != numbers.end()) {
        c.*(it->second) = v.as<double>();
      } else {
        std::string known = "serial, baud, frame_timeout";
        for (const auto& [name, field] : numbers) known += ", " + name;
        v.fail("ROBOT of agent '" + agent.name + "': unknown key '" + key + "' (known: " + known + ")");
      }
    }
    try {
      c.validate();
    } catch (const std::invalid_argument& e) {
      throw ConfigError(agent.where, "agent '" + agent.name + "': " + e.what());
    }
    return c;
  }

  SerialRobot robot_;
  SerialActuator actuator_;
  SerialSensor sensor_;
};

void append_number(std::string& out, double x) {
  char text[32];
  const auto result = std::to_chars(text, text + sizeof text, x);
  out.append(text, result.ptr);
}

}  // namespace

struct RealAgent::Parts {
  Parts(const WorldConfig& w, const AgentConfig& a, RealAgentOptions o, std::function<void(const std::string&)> l)
      : world(w), agent(a), options(std::move(o)), log(std::move(l)), plugins(default_plugin_path(w.directory)),
        directory(w.sender_names), self(*directory.find(a.name)), port(directory, topics, self, mailbox), link(a.address) {
    for (std::size_t i = 0; i < w.agents.size(); ++i) {
      const AgentConfig& peer = w.agents[i];
      if (peer.simulated || i == self) continue;
      if (peer.address.empty()) {
        peers_without_address.push_back(peer.name);
      } else {
        peers.emplace(static_cast<std::uint32_t>(i), resolve_udp(peer.address, "ADDRESS of agent '" + peer.name + "'"));
      }
    }
    has_simulated = std::any_of(w.agents.begin(), w.agents.end(), [](const AgentConfig& c) { return c.simulated; });
    if (options.server) server = resolve_udp(*options.server, "--server");
    if (!a.controller.empty()) law = std::make_unique<ControlLawHost>(w, a, plugins, port);
    if (a.robot) {
      robot = std::make_unique<SerialDrive>(w, a);
    } else {
      robot = std::make_unique<EmulatedRobot>(w, a, plugins);
    }
    if (!options.record.empty()) {
      record.open(options.record, std::ios::binary);
      if (!record) throw std::runtime_error("cannot write the record file " + options.record.string());
      std::string header = "t";
      for (const std::string& s : w.behaviors[a.behavior].states) header += "," + s;
      for (const std::string& c : w.behaviors[a.behavior].commands) header += "," + c;
      record << header << "\n";
    }
  }

  // Messages that arrived at the agent's address become its next inbox.
  void take_datagrams(double now, RealAgentSummary& summary) {
    link.receive(
        [&](wire::DirectMessage& m) {
          const std::uint32_t* sender = directory.find(m.sender);
          const bool for_me = m.broadcast || std::find(m.to.begin(), m.to.end(), agent.name) != m.to.end();
          if (!sender || !for_me) {
            refuse(UdpEndpoint(), !sender ? "a message from '" + m.sender + "', who is not an agent of this world"
                                          : "a message from '" + m.sender + "' for other agents");
            ++summary.refused;
            return;
          }
          topics.add_type({m.type_hash, m.type_name});
          auto message = std::make_shared<SharedMessage>();
          message->sender = *sender;
          message->topic = topics.intern(m.topic);
          message->type_hash = m.type_hash;
          message->sent_at = m.sent_at;
          message->bytes = std::move(m.bytes);
          inbox.add(std::move(message), now, directory);
          ++summary.received;
        },
        [&](const UdpEndpoint& from, const std::string& reason) {
          ++summary.refused;
          refuse(from, reason);
        });
    inbox.hand_over(mailbox);
  }

  // The first refusal from a source, then every 100th: a flood must not drown the log.
  void refuse(const UdpEndpoint& from, const std::string& reason) {
    const std::string source = from == UdpEndpoint() ? "a peer" : from.address().to_string() + ":" + std::to_string(from.port());
    const std::uint64_t n = refusals[source]++;
    if (n % 100 == 0)
      log("refused a datagram from " + source + ": " + reason + (n ? " (" + std::to_string(n + 1) + " so far)" : ""));
  }

  // Each message once to every real peer it is for, and once to the server when simulated
  // agents may hear it: the server then routes it through the channel chain.
  void send_outbox(double now, RealAgentSummary& summary) {
    for (const OutgoingMessage& out : mailbox.outbox) {
      ++summary.sent;
      wire::DirectMessage m{agent.name, std::string(topics.name(out.topic)), out.type_hash, std::string(topics.type_name(out.type_hash)),
                            out.broadcast, {}, now, out.bytes};
      bool to_simulated = out.broadcast && has_simulated;
      for (std::uint32_t id : out.to) {
        m.to.push_back(directory.name(id));
        to_simulated = to_simulated || world.agents[id].simulated;
      }
      for (const auto& [id, address] : peers)
        if (out.broadcast || std::find(out.to.begin(), out.to.end(), id) != out.to.end()) {
          link.send(address, wire::FrameType::message, m);
          ++summary.datagrams_sent;
        }
      for (const std::string& name : peers_without_address)
        if (out.broadcast || std::find(m.to.begin(), m.to.end(), name) != m.to.end()) {
          if (summary.undeliverable++ == 0) log("agent '" + name + "' has no ADDRESS: messages to it are lost");
        }
      if (server && to_simulated) {
        link.send(*server, wire::FrameType::message, m);
        ++summary.datagrams_sent;
      }
    }
    mailbox.outbox.clear();
  }

  void write_record(double now, std::span<const double> state, std::span<const double> command) {
    if (!record.is_open()) return;
    std::string line;
    append_number(line, now);
    for (double x : state) append_number(line += ",", x);
    for (double u : command) append_number(line += ",", u);
    record << line << "\n";
  }

  const WorldConfig& world;
  const AgentConfig& agent;
  RealAgentOptions options;
  std::function<void(const std::string&)> log;
  PluginLoader plugins;
  AgentDirectory directory;
  TopicDirectory topics;
  std::uint32_t self;
  Mailbox mailbox;
  InboxFiller inbox;
  MailboxPort port;
  DirectLink link;
  std::map<std::uint32_t, UdpEndpoint> peers;  // real agents with an ADDRESS, by id
  std::vector<std::string> peers_without_address;
  bool has_simulated = false;
  std::optional<UdpEndpoint> server;
  std::unique_ptr<ControlLawHost> law;
  std::unique_ptr<Robot> robot;
  std::ofstream record;
  std::map<std::string, std::uint64_t> refusals;  // per source
};

RealAgent::RealAgent(const WorldConfig& world, const AgentConfig& agent, RealAgentOptions options, std::function<void(const std::string&)> log)
    : parts_(std::make_unique<Parts>(world, agent, std::move(options), std::move(log))) {
  if (parts_->law) parts_->law->init();
}

RealAgent::~RealAgent() {
  if (parts_->law) {
    try {
      parts_->law->destroy();
    } catch (...) {
      // Reported when run() ends normally; a destructor must not throw.
    }
  }
}

std::uint16_t RealAgent::port() const { return parts_->link.port(); }

RealAgentSummary RealAgent::run(const std::atomic<bool>& stop) {
  Parts& p = *parts_;
  const WorldConfig& world = p.world;
  const BehaviorConfig& behavior = world.behaviors[p.agent.behavior];
  std::vector<double> state(behavior.states.size()), command(behavior.commands.size(), 0.0);
  const double period = world.control_period();
  const auto period_ticks = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period));
  const std::uint64_t last_step =
      p.options.duration ? static_cast<std::uint64_t>(std::llround(*p.options.duration / period)) : std::numeric_limits<std::uint64_t>::max();
  RealAgentSummary summary;
  const Clock::time_point start = Clock::now();
  Clock::time_point due = start;
  for (std::uint64_t k = 0; k < last_step && !stop.load(std::memory_order_relaxed); ++k) {
    const double now = static_cast<double>(k) * period;
    p.robot->read(state);
    p.take_datagrams(now, summary);
    const bool mail = !p.mailbox.inbox.empty();
    p.port.accept();
    if (p.law) p.law->control(now, k, state, command, mail);
    p.robot->drive(command);
    p.send_outbox(now, summary);
    if (p.server) p.link.send(*p.server, wire::FrameType::state_report, wire::StateReport{p.agent.name, now, state});
    p.write_record(now, state, command);
    ++summary.steps;
    due += period_ticks;
    const Clock::time_point after = Clock::now();
    if (after > due + period_ticks) {
      // More than a period behind: start again from now rather than rush to catch up.
      ++summary.late_steps;
      due = after;
    }
    std::this_thread::sleep_until(due);
  }
  if (p.law) p.law->destroy();
  return summary;
}

}  // namespace ascari
