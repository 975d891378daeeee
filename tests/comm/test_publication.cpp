// What a control law in an agent process publishes reaches the server as changes only, and
// the server's copy ends up equal to what the law holds; malformed shapes and names are
// refused, never drawn.
#include "frame_codec.hpp"
#include "publication.hpp"

#include <gtest/gtest.h>

using namespace ascari;

namespace {
// Through a real frame, as between the processes.
wire::Publication over_the_wire(const wire::Publication& p) {
  wire::FrameEncoder encoder;
  wire::StepCommands c{{{0, {}, {}, p}}};
  const auto frame = encoder.encode(wire::FrameType::step_commands, 0, 1, c);
  wire::StepCommands out;
  wire::decode_payload(std::span<const std::uint8_t>(frame).subspan(wire::header_size), out);
  return out.agents.at(0).published;
}
}  // namespace

TEST(Publication, OnlyWhatChangedIsSentAndTheCopyMatches) {
  Publisher law;
  Drawings& drawings = law.drawings();
  Metrics& metrics = law.metrics();
  PublicationTracker tracker;
  Publisher copy;
  wire::Publication p;

  drawings.layer("map").line({0, 0}, {1, 1}).text({0, 0}, "A");
  drawings.layer("target").point({2, 2});
  metrics.set("goals", 1);
  metrics.sample("error", 0.1, 5);
  tracker.collect(law, p);
  EXPECT_EQ(p.layers.size(), 2u);
  EXPECT_EQ(p.values.size(), 1u);
  ASSERT_EQ(p.series.size(), 1u);
  apply(over_the_wire(p), copy);

  tracker.collect(law, p);
  EXPECT_TRUE(p.empty()) << "nothing changed, nothing sent";

  drawings.layer("target").clear();
  drawings.layer("target").point({3, 3});
  metrics.add("goals");
  metrics.set("other", 0);
  metrics.sample("error", 0.2, 4);
  metrics.sample("error", 0.3, 2);
  tracker.collect(law, p);
  ASSERT_EQ(p.layers.size(), 1u);
  EXPECT_EQ(p.layers[0].name, "target");
  EXPECT_EQ(p.values.size(), 2u);
  ASSERT_EQ(p.series.size(), 1u);
  EXPECT_EQ(p.series[0].samples.size(), 2u) << "the new samples only";
  apply(over_the_wire(p), copy);

  ASSERT_EQ(copy.drawings().layers().size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(copy.drawings().layers()[k].name(), drawings.layers()[k].name());
    EXPECT_EQ(copy.drawings().layers()[k].shapes(), drawings.layers()[k].shapes());
  }
  EXPECT_EQ(copy.metrics().values(), metrics.values());
  ASSERT_EQ(copy.metrics().series().size(), 1u);
  EXPECT_EQ(copy.metrics().series()[0].samples, metrics.series()[0].samples);
}

TEST(Publication, MalformedShapesAndNamesAreRefused) {
  Publisher copy;
  wire::Publication bad_shape;
  bad_shape.layers.push_back({"x", {Shape{Shape::Kind::circle, {}, {}, 1, 1, false, {}}}});
  EXPECT_THROW(apply(bad_shape, copy), wire::ProtocolError);
  wire::Publication bad_kind;
  bad_kind.layers.push_back({"x", {Shape{static_cast<Shape::Kind>(9), {{0, 0}}, {}, 1, 1, false, {}}}});
  EXPECT_THROW(apply(bad_kind, copy), wire::ProtocolError);
  wire::Publication bad_name;
  bad_name.values.push_back({"9 lives", 1});
  try {
    apply(bad_name, copy);
    FAIL() << "no error";
  } catch (const wire::ProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find("metric name '9 lives'"), std::string::npos) << e.what();
  }
}

TEST(Metrics, NamesAreCheckedWhereTheyAreReported) {
  Metrics m;
  EXPECT_THROW(m.set("", 1), std::invalid_argument);
  EXPECT_THROW(m.add("a b"), std::invalid_argument);
  EXPECT_THROW(m.sample("_x", 0, 1), std::invalid_argument);
  m.add("tasks.done");
  m.add("tasks.done", 2);
  ASSERT_EQ(m.values().size(), 1u);
  EXPECT_EQ(m.values()[0].second, 3);
}

// A watched value is read when the metrics are, in the order first reported, and an agent
// process sends it when it changed, like a value set.
TEST(Metrics, AWatchedValueIsReadWhenReported) {
  Publisher law;
  Metrics& metrics = law.metrics();
  std::uint64_t sent = 0;
  double error = 0.5;
  metrics.set("goals", 1);
  metrics.watch("sent", sent);
  metrics.watch("error", error);
  EXPECT_THROW(metrics.watch("not a name", sent), std::invalid_argument);
  sent = 7;
  ASSERT_EQ(metrics.values().size(), 3u);
  EXPECT_EQ(metrics.values()[1], (std::pair<std::string, double>{"sent", 7}));
  EXPECT_EQ(metrics.values()[2].second, 0.5);

  PublicationTracker tracker;
  wire::Publication p;
  tracker.collect(law, p);
  EXPECT_EQ(p.values.size(), 3u);
  tracker.collect(law, p);
  EXPECT_TRUE(p.values.empty()) << "nothing changed, nothing sent";
  ++sent;
  metrics.set("sent", 100);  // watched: the counter counts
  tracker.collect(law, p);
  ASSERT_EQ(p.values.size(), 1u);
  EXPECT_EQ(p.values[0].name, "sent");
  EXPECT_EQ(p.values[0].value, 8);
}
