// Typed transceivers over real mailboxes: round trips of many types, topic isolation,
// 1-to-1 / 1-to-N / broadcast addressing, refusing a message of another type, the bytes on the
// wire (cereal's binary archive), and refusing bytes that do not decode.
#include "mailbox.hpp"

#include <ascari/neighbours.hpp>
#include <ascari/transceiver.hpp>

#include <gtest/gtest.h>

#include <cereal/archives/binary.hpp>
#include <cereal/types/array.hpp>
#include <cereal/types/map.hpp>
#include <cereal/types/memory.hpp>
#include <cereal/types/optional.hpp>
#include <cereal/types/string.hpp>
#include <cereal/types/tuple.hpp>
#include <cereal/types/vector.hpp>

#include <functional>
#include <optional>
#include <sstream>
#include <tuple>

using namespace ascari;

namespace {

struct Pose {
  double x = 0, y = 0, theta = 0;
  template <class A> void serialize(A& a) { a(x, y, theta); }
  bool operator==(const Pose&) const = default;
};

struct Plan {
  std::string owner;
  std::vector<Pose> waypoints;
  std::map<std::string, std::vector<int>> locks;
  std::optional<double> deadline;
  std::array<std::uint8_t, 3> flags{};
  std::tuple<int, std::string> tag;
  template <class A> void serialize(A& a) { a(owner, waypoints, locks, deadline, flags, tag); }
  bool operator==(const Plan&) const = default;
};

// A plan whose string and containers grow with n, and whose optional is set for odd n only:
// a message decoded over a larger one before it would show what it left.
Plan plan_of_size(int n) {
  Plan p{std::string(static_cast<std::size_t>(n) * 20, static_cast<char>('a' + n)), {}, {}, std::nullopt, {}, {n, "n"}};
  p.waypoints.assign(static_cast<std::size_t>(n), Pose{1.0 * n, 2, 3});
  if (n % 2) p.deadline = n;
  return p;
}

// Values cereal records something about in an archive: a class version (written once per
// archive), shared pointers (an id per object), a virtual base (serialized once per archive).
struct Versioned {
  int value = 0;
  int added_in_2 = 0;
  template <class A> void serialize(A& a, const std::uint32_t version) {
    a(value);
    if (version >= 2) a(added_in_2);
  }
  bool operator==(const Versioned&) const = default;
};

struct Shared {
  std::shared_ptr<int> first, second;  // the same object, or not
  template <class A> void serialize(A& a) { a(first, second); }
};

struct Base {
  int base = 0;
  template <class A> void serialize(A& a) { a(base); }
};
struct Derived : virtual Base {
  int own = 0;
  template <class A> void serialize(A& a) { a(cereal::virtual_base_class<Base>(this), own); }
};

// A real agent's setup for transceivers: only messages() matters here.
class Agent final : public AgentSetup {
public:
  Agent(const AgentDirectory& directory, TopicDirectory& topics, std::uint32_t id)
      : id_(id), directory_(directory), port_(directory, topics, id, mailbox_), name_(directory.name(id)) {}
  const std::string& name() const override { return name_; }
  const std::string& behavior() const override { return empty_; }
  const std::vector<std::string>& state_names() const override { return none_; }
  const std::vector<std::string>& command_names() const override { return none_; }
  const Parameters& parameters() const override { return parameters_; }
  const Parameters& world() const override { return parameters_; }
  const std::vector<std::string>& agents() const override { return directory_.names(); }
  const std::vector<Obstacle>& obstacles() const override { return no_obstacles_; }
  double control_period() const override { return 0.01; }
  std::uint64_t seed() const override { return 0; }
  MessagePort& messages() override { return port_; }

  std::uint32_t id_;
  const AgentDirectory& directory_;
  const std::vector<Obstacle> no_obstacles_;
  Mailbox mailbox_;
  InboxFiller inbox_;
  MailboxPort port_;

private:
  std::string name_, empty_;
  std::vector<std::string> none_;
  Parameters parameters_;
};

// An ideal channel by hand: every outbox message reaches its addressees (broadcast: all but
// the sender), as the router would with no COMMUNICATION stages.
void exchange(std::vector<Agent*> agents, double now) {
  for (Agent* from : agents) {
    for (const OutgoingMessage& m : from->mailbox_.outbox)
      for (Agent* to : agents) {
        const bool addressed = m.broadcast ? to != from : std::find(m.to.begin(), m.to.end(), to->id_) != m.to.end();
        if (addressed)
          to->inbox_.add(std::make_shared<const SharedMessage>(SharedMessage{from->id_, m.topic, m.type_hash, now - 0.01, 0, m.bytes}), now,
                         from->directory_);
      }
    from->mailbox_.outbox.clear();
  }
  for (Agent* a : agents) {
    a->inbox_.hand_over(a->mailbox_);
    a->port_.accept();
  }
}

}  // namespace

CEREAL_CLASS_VERSION(Versioned, 2)

namespace {

template <class T>
std::size_t messages_handed_out(Receiver<T>& in) {
  std::size_t calls = 0;
  in.receive([&](const Message<T>&) { ++calls; });
  return calls;
}

class Transceivers : public ::testing::Test {
protected:
  AgentDirectory directory{{"a", "b", "c"}};
  TopicDirectory topics;
  Agent a{directory, topics, 0}, b{directory, topics, 1}, c{directory, topics, 2};
};

}  // namespace

TEST_F(Transceivers, RoundTripNestedTypes) {
  Sender<Plan> out(a, "plan");
  Receiver<Plan> in(b, "plan");
  const Plan plan{"a", {{1, 2, 3}, {4, 5, 6}}, {{"n1", {1, 2}}, {"n2", {}}}, 12.5, {1, 2, 3}, {7, "seven"}};
  out.send(plan);
  exchange({&a, &b, &c}, 1.0);
  const auto got = in.receive();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].data, plan);
  EXPECT_EQ(got[0].sender, "a");
  EXPECT_DOUBLE_EQ(got[0].delivered_at, 1.0);
  EXPECT_TRUE(in.receive().empty()) << "each message is received once";
}

TEST_F(Transceivers, RoundTripPlainTypesAndContainers) {
  Transceiver<std::vector<std::string>> words(a, "words");
  Receiver<std::vector<std::string>> words_in(b, "words");
  Transceiver<double> number(a, "number");
  Receiver<double> number_in(c, "number");
  words.send({"hello", "", "world"});
  number.send(2.75);
  exchange({&a, &b, &c}, 0.5);
  EXPECT_EQ(words_in.receive().at(0).data, (std::vector<std::string>{"hello", "", "world"}));
  EXPECT_EQ(number_in.receive().at(0).data, 2.75);
}

TEST_F(Transceivers, TopicsAreIsolated) {
  Sender<Pose> pose(a, "pose");
  Sender<Pose> other(a, "other");
  Receiver<Pose> in(b, "pose");
  pose.send({1, 1, 1});
  other.send({2, 2, 2});
  exchange({&a, &b, &c}, 0.1);
  const auto got = in.receive();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].data, (Pose{1, 1, 1}));
}

TEST_F(Transceivers, OneToOneOneToNAndBroadcast) {
  Sender<int> out(a, "n");
  Receiver<int> at_a(a, "n"), at_b(b, "n"), at_c(c, "n");
  out.send_to("b", 1);
  out.send_to(std::vector<std::string>{"b", "c"}, 2);
  out.send(3);
  exchange({&a, &b, &c}, 0.1);
  auto values = [](const std::vector<Message<int>>& ms) {
    std::vector<int> v;
    for (const auto& m : ms) v.push_back(m.data);
    return v;
  };
  EXPECT_EQ(values(at_a.receive()), (std::vector<int>{}));
  EXPECT_EQ(values(at_b.receive()), (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(values(at_c.receive()), (std::vector<int>{2, 3}));
}

TEST_F(Transceivers, UnreadMessagesWaitForTheNextReceive) {
  Sender<int> out(a, "n");
  Receiver<int> in(b, "n");
  out.send(1);
  exchange({&a, &b}, 0.1);
  out.send(2);
  exchange({&a, &b}, 0.2);
  const auto got = in.receive();
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].data, 1);
  EXPECT_EQ(got[1].data, 2);
}

// Steps with mail and steps without, in turn: the messages of a step without mail are set
// aside, not destroyed, and the next mail reuses them. Plans hold strings and containers of
// other sizes at each step, so that a message left from before would show.
TEST_F(Transceivers, StepsWithoutMailBetweenStepsWithMail) {
  Sender<Plan> out(a, "plan");
  Receiver<Plan> in(b, "plan");
  const std::vector<std::vector<int>> steps{{3, 1, 2}, {}, {1}, {}, {}, {4, 2, 5, 1, 3}, {2, 2}, {}, {6}};
  const std::vector<Message<Plan>>* first = nullptr;
  double now = 0;
  for (const std::vector<int>& sent : steps) {
    for (int n : sent) out.send(plan_of_size(n));
    exchange({&a, &b}, now += 0.1);
    const std::vector<Message<Plan>>& got = in.receive();
    if (!first) first = &got;
    EXPECT_EQ(&got, first) << "receive() returns the receiver's own vector at every step";
    ASSERT_EQ(got.size(), sent.size()) << "at t = " << now;
    for (std::size_t k = 0; k < sent.size(); ++k) {
      EXPECT_EQ(got[k].data, plan_of_size(sent[k])) << "message " << k << " at t = " << now;
      EXPECT_EQ(got[k].sender, "a");
      EXPECT_DOUBLE_EQ(got[k].delivered_at, now);
    }
  }
}

// receive(on_message) hands each message to a function, decoded into one message reused for
// the next: every field as the vector gives it, each message once, unread ones waiting, and
// nothing left over from a larger message before it.
TEST_F(Transceivers, EachMessageHandedToAFunctionIsTheVectorsMessage) {
  Sender<Plan> out(a, "plan");
  Receiver<Plan> as_vector(b, "plan");
  Receiver<Plan> one_by_one(c, "plan");
  const std::vector<std::vector<int>> steps{{3, 1, 2}, {}, {5}, {4, 1}};
  double now = 0;
  for (std::size_t step = 0; step < steps.size(); ++step) {
    for (int n : steps[step]) out.send(plan_of_size(n));
    exchange({&a, &b, &c}, now += 0.1);
    if (step == 2) continue;  // not read at this step: the next call hands these out first
    const std::vector<Message<Plan>>& expected = as_vector.receive();
    std::size_t k = 0;
    one_by_one.receive([&](const Message<Plan>& m) {
      ASSERT_LT(k, expected.size()) << "at t = " << now;
      const Message<Plan>& e = expected[k++];
      EXPECT_EQ(m.data, e.data) << "message " << k - 1 << " at t = " << now;
      EXPECT_EQ(m.sender, e.sender);
      EXPECT_EQ(m.sender_id, e.sender_id);
      EXPECT_EQ(m.sent_at, e.sent_at);
      EXPECT_EQ(m.delivered_at, e.delivered_at);
    });
    EXPECT_EQ(k, expected.size()) << "at t = " << now;
  }
  EXPECT_EQ(messages_handed_out(one_by_one), 0u) << "each message is handed out once";
}

// Neighbours keeps each sender's newest message, whether it takes them from the receiver one by
// one (receive_from) or from the vector.
TEST_F(Transceivers, NeighboursKeepEachSendersNewestMessageEitherWay) {
  Sender<Pose> from_a(a, "pose"), from_c(c, "pose");
  Receiver<Pose> in(b, "pose");
  Neighbours<Pose> one_by_one, from_vector;
  const auto latest = [](const Neighbours<Pose>& n) {
    std::map<std::uint32_t, double> x_by_id;
    for (const auto& e : n) x_by_id[e.id] = e.data.x;
    return x_by_id;
  };
  const std::vector<std::vector<std::pair<Sender<Pose>*, double>>> steps{{{&from_a, 1}, {&from_c, 2}}, {{&from_a, 3}, {&from_a, 4}}, {}, {{&from_c, 5}}};
  double now = 0;
  for (const auto& sent : steps) {
    for (const auto& [sender, x] : sent) sender->send(Pose{x, 0, 0});
    exchange({&a, &b, &c}, now += 0.1);
    if (now < 0.25) {
      one_by_one.receive_from(in);
    } else {
      from_vector.hear(in.receive());  // the same messages from here on, the other way
    }
  }
  // Of two messages sent at one step, the later counts.
  EXPECT_EQ(latest(one_by_one), (std::map<std::uint32_t, double>{{0, 4}, {2, 2}}));
  EXPECT_EQ(latest(from_vector), (std::map<std::uint32_t, double>{{2, 5}}));
  for (const auto& e : one_by_one) EXPECT_DOUBLE_EQ(e.sent_at, e.id == 0 ? 0.2 - 0.01 : 0.1 - 0.01);
}

TEST_F(Transceivers, AMessageOfAnotherTypeIsRefusedNamingBothTypes) {
  Sender<Pose> out(a, "shared");
  Receiver<std::vector<double>> in(b, "shared");
  Receiver<std::vector<double>> one_by_one(c, "shared");
  out.send({1, 2, 3});
  exchange({&a, &b, &c}, 0.1);
  const auto expect_refusal = [](const std::function<void()>& receive, const std::string& agent) {
    try {
      receive();
      FAIL() << "a Pose was read as a vector";
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("topic 'shared': a message from 'a' has type '"), std::string::npos) << what;
      EXPECT_NE(what.find("Pose"), std::string::npos) << what;
      EXPECT_NE(what.find("but agent '" + agent + "' receives 'std::vector<double"), std::string::npos) << what;
    }
  };
  expect_refusal([&] { in.receive(); }, "b");
  expect_refusal([&] { one_by_one.receive([](const Message<std::vector<double>>&) { ADD_FAILURE() << "handed out"; }); }, "c");
}

TEST_F(Transceivers, OneAgentCannotUseATopicWithTwoTypes) {
  Sender<Pose> first(a, "t");
  EXPECT_THROW(Receiver<int>(a, "t"), std::invalid_argument);
  EXPECT_NO_THROW(Receiver<Pose>(a, "t"));
}

// Only a host's bug could ask for a topic it never opened; it is told which, never UB.
TEST_F(Transceivers, ATopicNeverOpenedIsAnErrorNamingIt) {
  Sender<int> out(a, "n");
  const std::vector<std::uint8_t> bytes{1};
  try {
    a.port_.send(1, {}, bytes);
    FAIL();
  } catch (const std::out_of_range& e) {
    EXPECT_STREQ(e.what(), "MailboxPort::send: topic 1 was not opened");
  }
  try {
    a.port_.take(7);
    FAIL();
  } catch (const std::out_of_range& e) {
    EXPECT_STREQ(e.what(), "MailboxPort::take: topic 7 was not opened");
  }
  EXPECT_TRUE(a.mailbox_.outbox.empty());
}

TEST_F(Transceivers, SendingToAnUnknownAgentIsAnError) {
  Sender<int> out(a, "n");
  try {
    out.send_to("zed", 1);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "topic 'n': no agent 'zed' to send to");
  }
  EXPECT_TRUE(a.mailbox_.outbox.empty());
}

// Peers built with cereal's own binary archive (docs/hardware.md's senders, other tools) read
// and write the same bytes.
TEST_F(Transceivers, TheBytesAreThoseOfCerealsBinaryArchive) {
  const Plan plan{"a", {{1, 2, 3}, {4, 5, 6}}, {{"n1", {1, 2}}, {"n2", {}}}, 12.5, {1, 2, 3}, {7, "seven"}};
  std::ostringstream cereal_bytes;
  {
    cereal::BinaryOutputArchive archive(cereal_bytes);
    archive(plan);
  }
  Sender<Plan> out(a, "plan");
  // A longer message first: the sender's buffer, reused, is then larger than the second one.
  Plan longer = plan;
  longer.owner.assign(500, 'x');
  out.send(longer);
  out.send(plan);
  ASSERT_EQ(a.mailbox_.outbox.size(), 2u);
  const std::vector<std::uint8_t>& sent = (a.mailbox_.outbox.begin() + 1)->bytes;
  EXPECT_EQ(std::string(sent.begin(), sent.end()), cereal_bytes.str());
}

// A message whose bytes do not decode as the receiver's type (same type name, another layout:
// a peer built from other sources) is refused naming the topic, the sender and the type, and
// never resizes a container to a size read from garbage, with either receive().
namespace {

void refuse_bytes_that_do_not_decode(Agent& a, Agent& b, const std::function<void(Receiver<Plan>&)>& receive) {
  Sender<Plan> out(a, "plan");
  Receiver<Plan> in(b, "plan");
  const Plan plan{"a", {{1, 2, 3}}, {}, std::nullopt, {}, {1, "x"}};
  auto refusal = [&](auto&& corrupt) -> std::string {
    out.send(plan);
    EXPECT_EQ(a.mailbox_.outbox.size(), 1u);
    corrupt(a.mailbox_.outbox.begin()->bytes);
    exchange({&a, &b}, 0.1);
    try {
      receive(in);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "decoded";
  };
  const std::string prefix = "topic 'plan': the message from 'a' does not decode as ";
  const std::string early = refusal([](std::vector<std::uint8_t>& bytes) { bytes.resize(bytes.size() - 3); });
  EXPECT_EQ(early.rfind(prefix, 0), 0u) << early;
  EXPECT_NE(early.find("Plan: the message ends early: "), std::string::npos) << early;
  // The owner string's length, the first 8 bytes, made huge.
  const std::string huge = refusal([](std::vector<std::uint8_t>& bytes) { std::fill_n(bytes.begin(), 8, 0x7f); });
  EXPECT_EQ(huge.rfind(prefix, 0), 0u) << huge;
  EXPECT_NE(huge.find("a container announces 9187201950435737471 elements at byte 8 with only"), std::string::npos) << huge;
  // And the receiver goes on with the next good message.
  out.send(plan);
  exchange({&a, &b}, 0.2);
  EXPECT_EQ(in.receive().at(0).data, plan);
}

}  // namespace

TEST_F(Transceivers, BytesThatDoNotDecodeAreRefusedNamingTopicSenderAndType) {
  for (const bool one_by_one : {false, true}) {
    SCOPED_TRACE(one_by_one ? "receive(on_message)" : "receive()");
    Agent sender{directory, topics, 0}, receiver{directory, topics, 1};
    refuse_bytes_that_do_not_decode(sender, receiver, [one_by_one](Receiver<Plan>& in) {
      if (one_by_one) {
        in.receive([](const Message<Plan>&) {});
      } else {
        in.receive();
      }
    });
  }
}

// Each message is a cereal archive of its own, even when its values leave something in the
// archive (a class version, shared pointers, a virtual base) and messages of plain types come
// between them on the same thread: the bytes are those of a fresh cereal archive each time,
// and every message decodes as sent.
TEST_F(Transceivers, MessagesAreArchivesOfTheirOwnWhateverCameBefore) {
  Sender<Versioned> versioned(a, "versioned");
  Sender<Shared> shared(a, "shared");
  Sender<Derived> derived(a, "derived");
  Sender<Pose> pose(a, "pose");
  Receiver<Versioned> versioned_in(b, "versioned");
  Receiver<Shared> shared_in(b, "shared");
  Receiver<Derived> derived_in(b, "derived");
  Receiver<Pose> pose_in(b, "pose");
  const auto cereal_bytes = [](const auto& value) {
    std::ostringstream out;
    {
      cereal::BinaryOutputArchive archive(out);
      archive(value);
    }
    return out.str();
  };
  const auto last_sent = [&] {
    const OutgoingMessage& m = *(a.mailbox_.outbox.end() - 1);
    return std::string(m.bytes.begin(), m.bytes.end());
  };
  for (int k = 0; k < 3; ++k) {
    SCOPED_TRACE(k);
    const Versioned v{k, 10 + k};
    versioned.send(v);
    EXPECT_EQ(last_sent(), cereal_bytes(v));
    pose.send(Pose{1.0 * k, 2, 3});
    const auto one = std::make_shared<int>(k);
    const Shared same{one, one}, apart{one, std::make_shared<int>(k + 1)};
    shared.send(same);
    EXPECT_EQ(last_sent(), cereal_bytes(same));
    shared.send(apart);
    Derived d;
    d.base = 100 + k;
    d.own = 200 + k;
    derived.send(d);
    EXPECT_EQ(last_sent(), cereal_bytes(d));
    versioned.send(v);  // after everything else, on the same thread
    EXPECT_EQ(last_sent(), cereal_bytes(v));
    exchange({&a, &b}, 0.1 * (k + 1));

    const auto& vs = versioned_in.receive();
    ASSERT_EQ(vs.size(), 2u);
    EXPECT_EQ(vs[0].data, v);
    EXPECT_EQ(vs[1].data, v);
    ASSERT_EQ(pose_in.receive().size(), 1u);
    const auto& shares = shared_in.receive();
    ASSERT_EQ(shares.size(), 2u);
    ASSERT_TRUE(shares[0].data.first && shares[0].data.second);
    EXPECT_EQ(shares[0].data.first, shares[0].data.second) << "one object, as sent";
    EXPECT_EQ(*shares[0].data.first, k);
    ASSERT_TRUE(shares[1].data.first && shares[1].data.second);
    EXPECT_NE(shares[1].data.first, shares[1].data.second);
    EXPECT_EQ(*shares[1].data.second, k + 1);
    const auto& ds = derived_in.receive();
    ASSERT_EQ(ds.size(), 1u);
    EXPECT_EQ(ds[0].data.base, 100 + k);
    EXPECT_EQ(ds[0].data.own, 200 + k);
  }
}
