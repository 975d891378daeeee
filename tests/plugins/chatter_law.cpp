// Talks on a topic every control step and reports what it hears through its commands, so
// tests can see delivery from the outside:
//   heard    - messages received so far
//   lag      - steps between the last message's sending and now
//   order_ok - 1 while every sender's messages arrived in sending order
// Parameters: topic (default "chat"), to (list of names; absent: broadcast), silent (bool),
// payload (number of doubles in each message, default 3).
// With commands echo_heard, echo_lag, echo_sender, echo_x it also listens to the echo_world
// test plugin's "echo" topic: echoes so far, steps since the last one was sent, its sender
// id, and the world's first agent's x it carried.
#include "world_messages.hpp"

#include <ascari/transceiver.hpp>

#include <algorithm>
#include <array>
#include <map>
#include <memory>
#include <optional>

namespace {

using ascari_test::Chat;
using ascari_test::Echo;

class ChatterLaw : public ascari::ControlLaw {
public:
  static ascari::PluginDescription describe() {
    return {"chatter_law", "1", "talks and listens on a topic; reports in its commands", {}};
  }
  void init(ascari::AgentSetup& agent) override {
    name_ = agent.name();
    channel_ = std::make_unique<ascari::Transceiver<Chat>>(agent, agent.parameters().get<std::string>("topic", "chat"));
    to_ = agent.parameters().get("to", std::vector<std::string>{});
    silent_ = agent.parameters().get("silent", false);
    payload_ = agent.parameters().get("payload", 3);
    heard_ = agent.command("heard");
    lag_ = agent.command("lag");
    order_ = agent.command("order_ok");
    const std::vector<std::string>& commands = agent.command_names();
    if (std::find(commands.begin(), commands.end(), "echo_heard") != commands.end()) {
      echoes_ = std::make_unique<ascari::Receiver<Echo>>(agent, "echo");
      echo_ids_ = {agent.command("echo_heard"), agent.command("echo_lag"), agent.command("echo_sender"), agent.command("echo_x")};
    }
  }
  void control(ascari::ControlStep& step) override {
    for (const ascari::Message<Chat>& m : channel_->receive()) {
      ++heard_count_;
      if (m.sender != m.data.from || m.data.nested.at("k").size() != 2) throw std::runtime_error("message garbled");
      std::uint64_t& last = last_step_[m.sender];
      if (m.data.step < last) order_ok_ = 0;
      last = m.data.step;
      step.command(lag_, static_cast<double>(step.step() - m.data.step));
    }
    step.command(heard_, heard_count_);
    step.command(order_, order_ok_);
    if (echoes_)
      for (const ascari::Message<Echo>& e : echoes_->receive()) {
        if (e.sender != "world/echo_world") throw std::runtime_error("an echo from " + e.sender);
        step.command(echo_ids_[0], step.command(echo_ids_[0]) + 1);
        step.command(echo_ids_[1], static_cast<double>(step.step() - e.data.step));
        step.command(echo_ids_[2], e.sender_id);
        step.command(echo_ids_[3], e.data.first_x);
      }
    if (silent_) return;
    Chat c{step.step(), name_, std::vector<double>(static_cast<std::size_t>(payload_), 1.5), {{"k", {1, 2}}}};
    if (to_.empty()) {
      channel_->send(c);
    } else {
      channel_->send_to(to_, c);
    }
  }

private:
  std::string name_;
  std::unique_ptr<ascari::Transceiver<Chat>> channel_;
  std::vector<std::string> to_;
  bool silent_ = false;
  int payload_ = 3;
  double heard_count_ = 0, order_ok_ = 1;
  std::map<std::string, std::uint64_t> last_step_;
  ascari::CommandId heard_{}, lag_{}, order_{};
  std::unique_ptr<ascari::Receiver<Echo>> echoes_;
  std::array<ascari::CommandId, 4> echo_ids_{};
};

}  // namespace

ASCARI_PLUGIN(ChatterLaw)
