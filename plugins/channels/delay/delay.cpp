// delay: latency. Each (message, receiver) pair is delayed by mean + u seconds, u uniform in
// [-jitter, +jitter] and drawn per pair, the sum clamped at 0 (so with jitter > mean part of
// the mass sits at 0).
//
// Parameters:
//   mean    0.05  seconds added to every pair, >= 0
//   jitter  0     half-width (s, >= 0) of the uniform spread around the mean
//
// Example:
//   COMMUNICATION:
//   - plugin: delay
//     mean: 0.05
//     jitter: 0.01
//
// The server quantises a message's total delay to steps: it is readable at the control step
// round(delay / TIME_STEP) after the one it was sent in, and never before the next one. With
// jitter, two messages on one link may arrive in the other order (a later one can draw a
// shorter delay): jitter reorders messages; without jitter order is kept.
//
// Reproducibility: the draws come from ascari::LinkRandom (this stage's seed, one draw per
// message and link), so a pair's delay does not depend on other agents' traffic. With jitter 0
// nothing is drawn.
#include <ascari/filter_module.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace {

struct DelayParameters {
  double mean = 0.05;
  double jitter = 0.0;
};

double non_negative_seconds(const ascari::Parameters& parameters, const char* key, double fallback) {
  const ascari::Value* v = parameters.find(key);
  if (!v) return fallback;
  if (!v->is_number())
    v->fail(std::string(key) + ": expected a duration in seconds, got " +
            (v->is_scalar() ? "'" + v->as_string() + "'" : std::string("a list or map")));
  const double x = v->as_number();
  if (!(x >= 0.0 && std::isfinite(x))) v->fail(std::string(key) + " must be a finite number of seconds >= 0, got " + ascari::Value::format_number(x));
  return x;
}

class Delay : public ascari::FilterModule {
public:
  static ascari::PluginDescription describe() {
    const DelayParameters d;
    return {"delay",
            "1.0",
            "Delays each (message, receiver) pair by mean + uniform(-jitter, +jitter) seconds (clamped at 0), "
            "quantised to steps by the server; jitter can reorder messages on a link.",
            {{"mean", ascari::Value::format_number(d.mean), "latency in seconds (>= 0) added to every pair"},
             {"jitter", ascari::Value::format_number(d.jitter),
              "half-width in seconds (>= 0) of a uniform spread around the mean, drawn per pair from a seeded "
              "per-link stream; > 0 can reorder messages"}}};
  }

  void init(const ascari::ChannelSetup& setup) override {
    change(setup.parameters);
    random_ = ascari::LinkRandom(setup.seed);
  }
  void change(const ascari::Parameters& changed) override {
    parameters_.mean = non_negative_seconds(changed, "mean", parameters_.mean);
    parameters_.jitter = non_negative_seconds(changed, "jitter", parameters_.jitter);
  }

  // LinkRandom keeps nothing between draws, and the parameters are only read.
  bool concurrent_senders() const override { return true; }
  void forward(const ascari::MessageInfo& message, ascari::AgentId receiver, ascari::Verdict& verdict) override {
    if (parameters_.jitter == 0.0) {
      verdict.delay(parameters_.mean);
      return;
    }
    const double u = random_.uniform_in(message, receiver, -parameters_.jitter, parameters_.jitter);
    verdict.delay(std::max(0.0, parameters_.mean + u));
  }

private:
  DelayParameters parameters_;
  ascari::LinkRandom random_;
};

}  // namespace

ASCARI_PLUGIN(Delay)
