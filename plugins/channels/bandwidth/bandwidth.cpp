// bandwidth: limited transmission rates, from the real serialized size of each message.
//
// Parameters:
//   sender_rate    0  bytes/s each agent can transmit; 0 = unlimited
//   receiver_rate  0  bytes/s each agent can receive; 0 = unlimited
//   queue          0  bytes of backlog each queue may hold, the message itself included;
//                     0 = unbounded. A message that would exceed it is dropped
//                     (reason "bandwidth queue full").
//   overhead       0  bytes added to every message's size (headers, framing)
//
// Example: a 2 kB/s radio with a 1 kB buffer per agent and 20 bytes of header per message.
//   COMMUNICATION:
//   - plugin: range
//   - plugin: bandwidth
//     sender_rate: 2000
//     receiver_rate: 2000
//     queue: 1000
//     overhead: 20
//
// Model. Every agent has a transmit queue and a receive queue, each a FIFO served at its
// rate. A message of b = size + overhead bytes that enters a queue at time t starts at
// max(t, free), where `free` is when the queue finishes its previous message, and finishes
// at start + b / rate; the delay it adds is finish - t. Before it enters, the queue's backlog
// (free - t) * rate + b is checked against `queue`; over it, the message is dropped and the
// queue is unchanged.
//   - Transmit queue (in receive()): once per message, whatever the number of receivers (a
//     broadcast or 1-to-N message goes on the air once). It enters at its send time plus the
//     message-wide delays of the stages before this one. Dropped here, the message is lost
//     for all its receivers.
//   - Receive queue (in forward()): once per (message, receiver). The message enters when the
//     transmit queue has finished sending it (store and forward), plus the per-receiver delays
//     of the stages before this one. Dropped here, only that receiver misses it.
// Queues serve messages in the order the server routes them (by send step, then sender);
// when earlier stages add different delays, a receive queue may serve a message that arrives
// later before one that arrives earlier. Put `bandwidth` before `delay` to avoid it.
// A broadcast that nobody is in range of still goes on the air: it uses the transmit queue.
// A message an earlier stage dropped in its receive() never reaches this stage.
// Saturated, a queue delivers exactly its rate; the server quantises the delays to steps.
#include <ascari/filter_module.hpp>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace {

struct BandwidthParameters {
  double sender_rate = 0;    // bytes/s, 0: unlimited
  double receiver_rate = 0;  // bytes/s, 0: unlimited
  double queue = 0;          // bytes, 0: unbounded
  double overhead = 0;       // bytes per message
};

double non_negative(const ascari::Parameters& parameters, const char* key, double fallback, const char* unit) {
  const ascari::Value* v = parameters.find(key);
  if (!v) return fallback;
  if (!v->is_number())
    v->fail(std::string(key) + ": expected a number of " + unit + ", got " +
            (v->is_scalar() ? "'" + v->as_string() + "'" : std::string("a list or map")));
  const double x = v->as_number();
  if (!(x >= 0.0 && std::isfinite(x)))
    v->fail(std::string(key) + " must be a finite number of " + unit + " >= 0, got " + ascari::Value::format_number(x));
  return x;
}

// One FIFO served at a fixed rate: when it is next free.
class RateQueue {
public:
  // Enters b bytes at time t; returns the delay (finish - t), or a negative number when the
  // backlog would exceed `limit` (0: none), in which case nothing changes.
  double enter(double t, double bytes, double rate, double limit) {
    const double wait = free_at_ > t ? free_at_ - t : 0.0;
    if (limit > 0 && wait * rate + bytes > limit) return -1.0;
    const double finish = (free_at_ > t ? free_at_ : t) + bytes / rate;
    free_at_ = finish;
    return finish - t;
  }

private:
  double free_at_ = -std::numeric_limits<double>::infinity();
};

class Bandwidth : public ascari::FilterModule {
public:
  static ascari::PluginDescription describe() {
    const BandwidthParameters d;
    return {"bandwidth",
            "1.0",
            "Per-agent transmit and receive rates (bytes/s of the serialized message plus overhead): each agent's "
            "transmit queue sends a message once, each receive queue takes it per receiver; a queue's backlog "
            "over `queue` bytes drops the message.",
            {{"sender_rate", ascari::Value::format_number(d.sender_rate), "bytes/s each agent transmits; 0 = unlimited"},
             {"receiver_rate", ascari::Value::format_number(d.receiver_rate), "bytes/s each agent receives; 0 = unlimited"},
             {"queue", ascari::Value::format_number(d.queue),
              "bytes of backlog a queue holds, the message included; more is dropped (\"bandwidth queue full\"); 0 = unbounded"},
             {"overhead", ascari::Value::format_number(d.overhead), "bytes added to each message's serialized size"}}};
  }

  void init(const ascari::ChannelSetup& setup) override {
    agents_ = setup.agents;
    change(setup.parameters);
  }
  // Queues keep their backlog across a change: messages already queued finish when they were
  // due, later ones go at the new rate. A rate changed to 0 (unlimited) lets later messages
  // pass without queueing; from 0 to a rate, the queues start empty.
  void change(const ascari::Parameters& changed) override {
    parameters_.sender_rate = non_negative(changed, "sender_rate", parameters_.sender_rate, "bytes/s");
    parameters_.receiver_rate = non_negative(changed, "receiver_rate", parameters_.receiver_rate, "bytes/s");
    parameters_.queue = non_negative(changed, "queue", parameters_.queue, "bytes");
    parameters_.overhead = non_negative(changed, "overhead", parameters_.overhead, "bytes");
    if (parameters_.sender_rate > 0 && senders_.empty()) senders_.assign(agents_, RateQueue{});
    if (parameters_.receiver_rate > 0 && receivers_.empty()) receivers_.assign(agents_, RateQueue{});
  }

  void receive(const ascari::MessageInfo& message, ascari::Verdict& verdict) override {
    if (parameters_.sender_rate <= 0) return;
    RateQueue& q = queue(senders_, message.sender);
    const double added = q.enter(message.sent_at + verdict.delay(), size(message), parameters_.sender_rate, parameters_.queue);
    if (added < 0) {
      verdict.drop("bandwidth queue full");
      return;
    }
    verdict.delay(added);
  }

  void forward(const ascari::MessageInfo& message, ascari::AgentId receiver, ascari::Verdict& verdict) override {
    if (parameters_.receiver_rate <= 0) return;
    // verdict.delay(): everything so far, the transmit queue of this stage included.
    RateQueue& q = queue(receivers_, receiver);
    const double added = q.enter(message.sent_at + verdict.delay(), size(message), parameters_.receiver_rate, parameters_.queue);
    if (added < 0) {
      verdict.drop("bandwidth queue full");
      return;
    }
    verdict.delay(added);
  }

private:
  double size(const ascari::MessageInfo& message) const { return static_cast<double>(message.bytes.size()) + parameters_.overhead; }
  static RateQueue& queue(std::vector<RateQueue>& queues, ascari::AgentId agent) {
    if (agent >= queues.size()) queues.resize(agent + 1);  // only if ChannelSetup::agents was short
    return queues[agent];
  }

  BandwidthParameters parameters_;
  std::size_t agents_ = 0;
  std::vector<RateQueue> senders_, receivers_;
};

}  // namespace

ASCARI_PLUGIN(Bandwidth)
