// Idles between its calls (ControlStep::idle_until) and shows when it ran, in the commands
// `calls` (how many), `last_call` (the time of the last), `heard` (messages taken on topic
// "wake") and `got` (the content of the last one: the time it was sent at).
//   idle       0   seconds it asks to idle after each call (0: it never asks)
//   talk_at    -1  the time of its first broadcast on "wake", which holds the time it is sent at (-1: never)
//   talk_every  0  seconds between its broadcasts (0: only one)
//   read_from   0  before this time it leaves its messages untaken
#include <ascari/transceiver.hpp>

#include <algorithm>
#include <optional>

class IdlingLaw : public ascari::ControlLaw {
public:
  static ascari::PluginDescription describe() {
    return {"idling_law",
            "1",
            "idles between calls and counts them",
            {{"idle", "0", "seconds idle after each call"},
             {"talk_at", "-1", "first broadcast"},
             {"talk_every", "0", "seconds between broadcasts"},
             {"read_from", "0", "take messages from then on"}}};
  }
  void init(ascari::AgentSetup& agent) override {
    idle_ = agent.parameters().get("idle", 0.0);
    talk_at_ = agent.parameters().get("talk_at", -1.0);
    talk_every_ = agent.parameters().get("talk_every", 0.0);
    first_talk_ = talk_at_;
    read_from_ = agent.parameters().get("read_from", 0.0);
    wake_.emplace(agent, "wake");
  }
  void control(ascari::ControlStep& step) override {
    const double t = step.time();
    step.command("calls", ++calls_);
    step.command("last_call", t);
    if (t >= read_from_)
      for (const ascari::Message<double>& m : wake_->receive()) {
        step.command("heard", ++heard_);
        step.command("got", m.data);
      }
    if (talk_at_ >= 0 && t >= talk_at_) {
      wake_->send(t);
      talk_at_ = talk_every_ > 0 ? talk_at_ + talk_every_ : -1;
    }
    if (idle_ > 0) step.idle_until(talk_at_ >= 0 ? std::min(t + idle_, talk_at_) : t + idle_);
  }
  void reset() override {
    calls_ = heard_ = 0;
    talk_at_ = first_talk_;
  }

private:
  double idle_ = 0, talk_at_ = -1, first_talk_ = -1, talk_every_ = 0, read_from_ = 0, calls_ = 0, heard_ = 0;
  std::optional<ascari::Transceiver<double>> wake_;
};

ASCARI_PLUGIN(IdlingLaw)
