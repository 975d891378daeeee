// Observers of real ascari-server processes: the viewer's client sees exactly the states the
// record file has; forged, cut-off and vanishing connections, and frozen observers, never
// crash or stall the server; the control channel pauses, steps, resumes, changes speed and
// stops, and a token keeps strangers out.
#include "live_server.hpp"
#include "observer_client.hpp"
#include "record_replay.hpp"

#include <QCoreApplication>
#include <QElapsedTimer>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <csignal>
#include <map>
#include <thread>

using namespace ascari;
using namespace ascari::test;
using Clock = std::chrono::steady_clock;

namespace {

// N unicycles driving with go_to_goal; one record row per agent per step.
std::string unicycles(const std::string& name, int n, double duration, const std::string& extra = "") {
  return write_config(name + ".yaml", R"(
WORLD:
  TIME_STEP: 0.01
  SEED: 3
  DURATION: )" + std::to_string(duration) + R"(
  N: )" + std::to_string(n) + R"(
  BEHAVIORS:
  - name: unicycle
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: 'v*cos(theta)', y: 'v*sin(theta)', theta: 'w'}
  AGENTS:
  - agent: r
    COUNT: N
    BEHAVIOR: unicycle
    CONTROLLER: go_to_goal
    COMMUNICATION_AREA: circle(5)
    INITIAL: {x: '10*cos(2*pi*i/N)', y: '10*sin(2*pi*i/N)', theta: 'rand(-pi, pi)'}
    goal: ['-10*cos(2*pi*i/N)', '-10*sin(2*pi*i/N)']
)" + extra);
}

bool process_until(const std::function<bool()>& done, std::chrono::milliseconds deadline) {
  const auto until = Clock::now() + deadline;
  while (!done() && Clock::now() < until) QCoreApplication::processEvents(QEventLoop::AllEvents, 10);
  return done();
}

nlohmann::json stats_of(const std::string& file) { return nlohmann::json::parse(read_file(file)); }

}  // namespace

TEST(LiveObservers, AnObserverSeesTheStatesOfTheRecord) {
  const std::string config = unicycles("recorded", 6, 2);
  const std::string record = temp_path("recorded.csv");
  // At real time: 60 snapshots in 2 s, so that the test, which looks at the scene only when
  // it gets to run (and then at the latest snapshot), sees at least 10 even on a busy machine.
  LiveServer server(config, {"--rtf", "1", "--record", record, "--quiet", "--paused"});

  viewer::Scene scene;
  viewer::ObserverClient client(scene, "127.0.0.1", static_cast<quint16>(server.port()), "");
  std::map<std::uint64_t, std::vector<double>> seen;  // by step
  QObject::connect(&client, &viewer::ObserverClient::scene_changed, [&] { seen[scene.step()] = scene.snapshot().states; });
  bool ended = false;
  QObject::connect(&client, &viewer::ObserverClient::ended, [&](const QString& reason, bool failed) {
    EXPECT_EQ(reason.toStdString(), "finished");
    EXPECT_FALSE(failed);
    ended = true;
  });
  client.start();
  ASSERT_TRUE(process_until([&] { return scene.has_world(); }, std::chrono::seconds(5))) << client.status().toStdString();
  EXPECT_EQ(scene.world().agents.size(), 6u);
  EXPECT_EQ(scene.world().agents[2].name, "r_2");
  EXPECT_EQ(scene.world().agents[2].radius, 5);
  EXPECT_EQ(scene.world().agents[2].controller, "go_to_goal");
  EXPECT_EQ(server.control("resume").rfind("ok ", 0), 0u);
  ASSERT_TRUE(process_until([&] { return ended; }, std::chrono::seconds(10)));
  EXPECT_EQ(server.wait().exit_code, 0);

  // Every state the observer saw is the record's row of that step, to the last bit.
  const viewer::Record r = viewer::load_record(record);
  ASSERT_EQ(r.frames(), 201u);
  ASSERT_GE(seen.size(), 10u);
  EXPECT_EQ(seen.rbegin()->first, 200u);  // the last state is sent at the end
  for (const auto& [step, states] : seen) {
    ASSERT_LE(step, 200u);
    const std::vector<double> row(r.values.begin() + static_cast<std::ptrdiff_t>(step * 18),
                                  r.values.begin() + static_cast<std::ptrdiff_t>((step + 1) * 18));
    EXPECT_EQ(states, row) << "step " << step;
  }
}

TEST(LiveObservers, MessageEventsReachTheObserver) {
  // Six beacons 6 m apart in a row, heard within 10 m: each hears only its neighbours; the
  // drop stage loses half of what is in range.
  const std::string config = write_config("events.yaml", R"(
WORLD:
  TIME_STEP: 0.01
  SEED: 5
  DURATION: 1
  BEHAVIORS:
  - name: u
    states: [x, y]
    DYNAMIC_MAP: {x: '0', y: '0'}
  AGENTS:
  - agent: b
    COUNT: 6
    BEHAVIOR: u
    CONTROLLER: beacon
    COMMUNICATION_AREA: circle(10)
    INITIAL: {x: '6*i', y: 0}
    period: 0.1
    offset: 'i*0.01'
  COMMUNICATION:
  - plugin: range
  - plugin: drop
    probability: 0.5
)");
  const std::string stats = temp_path("events.json");
  LiveServer server(config, {"--rtf", "2", "--stats", stats, "--paused"});
  // Counted frame by frame: every snapshot's events, not only the latest one's at each repaint.
  FrameReader observer(server.port());
  std::optional<FrameReader::Frame> frame = observer.next(std::chrono::seconds(5));
  ASSERT_TRUE(frame && frame->header.type == observer::FrameType::world);
  observer::World world;
  wire::decode_payload(frame->payload, world);
  server.control("resume");
  std::map<observer::Event::Kind, std::uint64_t> seen;
  std::uint64_t omitted = 0, snapshots = 0;
  std::optional<observer::End> end;
  std::size_t frames_after_end = 0;
  while ((frame = observer.next(std::chrono::seconds(10)))) {
    if (end) {
      ++frames_after_end;
      continue;
    }
    if (frame->header.type == observer::FrameType::end) {
      wire::decode_payload(frame->payload, end.emplace());
      continue;
    }
    if (frame->header.type != observer::FrameType::snapshot) continue;
    observer::Snapshot s;
    wire::decode_payload(frame->payload, s);
    s.validate(world);
    ++snapshots;
    omitted += s.events_omitted;
    for (const observer::Event& e : s.events) {
      ++seen[e.kind];
      if (e.kind == observer::Event::Kind::sent) continue;
      EXPECT_EQ(std::abs(static_cast<int>(e.sender) - static_cast<int>(e.receiver)), 1) << "out of range";
      EXPECT_EQ(s.names[e.topic], "beacon");
      EXPECT_DOUBLE_EQ(e.distance, 6.0) << "neighbours, 6 m apart";
      EXPECT_TRUE(std::isnan(e.rssi)) << "no radio stage";
      if (e.kind == observer::Event::Kind::dropped) {
        EXPECT_EQ(e.stage, 1);
        EXPECT_EQ(s.names[e.reason], "random loss");
      }
    }
  }
  EXPECT_TRUE(observer.closed()) << "the server closes after the end frame";
  ASSERT_TRUE(end) << "no end frame";
  EXPECT_EQ(end->reason, "finished");
  EXPECT_EQ(frames_after_end, 0u) << "the end frame is the last: the last state comes before it";
  const ProcessResult result = server.wait();
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const nlohmann::json j = stats_of(stats);
  EXPECT_GT(snapshots, 1u);
  EXPECT_EQ(omitted, 0u);  // far fewer than a snapshot's worth
  EXPECT_GT(seen[observer::Event::Kind::dropped], 0u);
  // Every snapshot reached this observer (the server says so): then every event did. An
  // observer that lags is by design sent fewer snapshots, and the events of one replaced
  // before it was written are not sent to that observer.
  if (result.err.find("took the last frames; sent all") != std::string::npos) {
    EXPECT_EQ(seen[observer::Event::Kind::sent], j["messages_sent"].get<std::uint64_t>());
    EXPECT_EQ(seen[observer::Event::Kind::delivered], j["messages_delivered"].get<std::uint64_t>());
    EXPECT_EQ(seen[observer::Event::Kind::dropped], j["messages_dropped"].get<std::uint64_t>());
  } else {
    EXPECT_LE(seen[observer::Event::Kind::delivered], j["messages_delivered"].get<std::uint64_t>()) << result.err;
  }
}

TEST(LiveObservers, LinksAreWhatTheChannelsFilterSays) {
  // Three beacons 4 m apart in a row, all within range of each other; a wall between the
  // middle one and the last: line_of_sight cuts b_1-b_2 and b_0-b_2, which areas alone would link.
  const std::string config = write_config("walled.yaml", R"(
WORLD:
  TIME_STEP: 0.01
  DURATION: 2
  BEHAVIORS:
  - name: u
    states: [x, y]
    DYNAMIC_MAP: {x: '0', y: '0'}
  AGENTS:
  - agent: b
    COUNT: 3
    BEHAVIOR: u
    CONTROLLER: beacon
    COMMUNICATION_AREA: circle(10)
    INITIAL: {x: '4*i', y: 0}
    period: 0.1
  OBSTACLES:
  - wall: [[6, -1], [6, 1]]
  COMMUNICATION:
  - plugin: range
  - plugin: line_of_sight
)");
  LiveServer server(config, {"--rtf", "2", "--quiet"});
  viewer::Scene scene;
  viewer::ObserverClient client(scene, "127.0.0.1", static_cast<quint16>(server.port()), "");
  std::vector<viewer::Link> links;
  QObject::connect(&client, &viewer::ObserverClient::scene_changed, [&] {
    if (scene.snapshot().time > 0.5) links = scene.links();
  });
  client.start();
  ASSERT_TRUE(process_until([&] { return !links.empty(); }, std::chrono::seconds(10)));
  ASSERT_EQ(links.size(), 1u);
  EXPECT_EQ(links[0].a, 0u);
  EXPECT_EQ(links[0].b, 1u);
  EXPECT_TRUE(links[0].a_hears_b && links[0].b_hears_a);
  EXPECT_EQ(server.wait().exit_code, 0);
}

TEST(LiveObservers, BadFramesAndVanishingPeersLeaveTheServerRunning) {
  const std::string config = unicycles("attacked", 4, 3);
  const std::string stats = temp_path("attacked.json");
  // Paused until every attack is done: a run that ended first would refuse the later ones at
  // the door (a busy machine may take longer than the run for them). A paused server serves
  // connections and sends snapshots as a running one does.
  LiveServer server(config, {"--rtf", "3", "--stats", stats, "--paused"});

  const auto refused = [&](const std::vector<std::uint8_t>& bytes) {
    Peer p(server.port());
    p.send(bytes);
    return p.closed(std::chrono::seconds(3));
  };
  std::vector<std::uint8_t> bad_magic = hello_frame();
  bad_magic[3] = '9';
  EXPECT_TRUE(refused(bad_magic));
  std::vector<std::uint8_t> huge = hello_frame();
  huge[11] = 0x40;  // a payload of 1 GiB
  EXPECT_TRUE(refused(huge));
  std::vector<std::uint8_t> forged = hello_frame();
  forged[observer::header_size + 8] = 0x7f;  // the client name's length: 2^63
  EXPECT_TRUE(refused(forged));
  std::vector<std::uint8_t> twice = hello_frame();
  const std::vector<std::uint8_t> again = hello_frame();
  twice.insert(twice.end(), again.begin(), again.end());
  EXPECT_TRUE(refused(twice));
  EXPECT_TRUE(refused(std::vector<std::uint8_t>(2000, 'x')));  // a control line too long
  {
    Peer half_header(server.port());
    half_header.send(std::span<const std::uint8_t>(hello_frame()).first(7));
  }
  {
    Peer half_payload(server.port());
    half_payload.send(std::span<const std::uint8_t>(hello_frame()).first(observer::header_size + 3));
  }
  {
    // An observer that leaves in the middle of a frame.
    Peer leaving(server.port());
    leaving.send(hello_frame());
    EXPECT_EQ(leaving.read(100, std::chrono::seconds(3)).size(), 100u);
  }
  { Peer silent(server.port()); }

  // A good observer is still served, and the run goes to its end.
  Peer good(server.port());
  good.send(hello_frame());
  EXPECT_GT(good.read(5000, std::chrono::seconds(3)).size(), 1000u);
  EXPECT_EQ(server.control("resume").rfind("ok ", 0), 0u);
  const ProcessResult result = server.wait();
  EXPECT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(stats_of(stats)["steps"], 300);
  for (const char* reason : {"bad magic bytes", "over the limit of 4096", "does not fit", "an observer sends nothing after its hello",
                             "a control line too long", "disconnected before its hello"})
    EXPECT_NE(result.err.find(reason), std::string::npos) << reason << " in:\n" << result.err;
}

TEST(LiveObservers, FrozenObserversNeitherSlowTheRunNorGrowItsMemory) {
  // 4000 agents: 160 kB per snapshot (3 states and 2 commands each), so that frozen observers
  // fill their sockets within the run. Parked, without control laws, on one thread: cheap to
  // step, so that the run keeps real time on a busy machine (a pool's workers meet at every
  // step, and each meeting waits for the last of them the machine gets round to).
  const std::string config = write_config("frozen.yaml", R"(
WORLD:
  TIME_STEP: 0.01
  DURATION: 3
  BEHAVIORS:
  - name: parked
    states: [x, y, theta]
    control_commands: [v, w]
    DYNAMIC_MAP: {x: '0', y: '0', theta: '0'}
  AGENTS:
  - agent: r
    COUNT: 4000
    BEHAVIOR: parked
    INITIAL: {x: 'i', y: 0, theta: 0}
)");
  // Two runs of that world side by side, both paced at real time and so under the same load:
  // one with two observers that stop reading (a peer that never reads, a viewer stopped with
  // SIGSTOP), its twin with one that takes everything. A busy machine may keep neither at real
  // time, so the frozen-watched run's wall time is compared with its twin's, not with 3 s.
  const std::string stats = temp_path("frozen.json"), twin_stats = temp_path("frozen-twin.json");
  LiveServer server(config, {"--rtf", "1", "--threads", "1", "--stats", stats, "--quiet", "--paused"});
  LiveServer twin(config, {"--rtf", "1", "--threads", "1", "--stats", twin_stats, "--quiet", "--paused"});
  Peer never_reads(server.port());
  never_reads.send(hello_frame());
  Process viewer({ASCARI_BIN_DIR "/ascari-viewer", "--server", "127.0.0.1:" + std::to_string(server.port())},
                 {"QT_QPA_PLATFORM=offscreen"});
  Peer reads_all(twin.port());
  reads_all.send(hello_frame());
  std::jthread reader([&](std::stop_token stop) {
    while (!stop.stop_requested() && !reads_all.closed(std::chrono::milliseconds(100))) {
    }
  });
  const auto observers_are = [](std::uint64_t n) { return [n](const std::string& s) { return status_field(s, "observers") == n; }; };
  const std::string watched = server.status_until(observers_are(2), std::chrono::seconds(20));
  ASSERT_EQ(status_field(watched, "observers"), 2u) << watched;
  const std::string twin_watched = twin.status_until(observers_are(1), std::chrono::seconds(20));
  ASSERT_EQ(status_field(twin_watched, "observers"), 1u) << twin_watched;
  viewer.send(SIGSTOP);
  const auto resumed = Clock::now();
  server.control("resume");
  twin.control("resume");
  // Memory once the run is under way (its buffers in use), then its peak while the observers
  // stay frozen: a server that queued what they do not take would grow by 160 kB a snapshot.
  const std::string under_way = server.status_until([](const std::string& s) { return status_field(s, "step") >= 30; },
                                                    std::chrono::seconds(20));
  ASSERT_GE(status_field(under_way, "step"), 30u) << under_way;
  const long early = server.rss_kib();
  long peak = early;
  const auto give_up = Clock::now() + std::chrono::seconds(30);
  while (status_field(server.control("status"), "step") < 280 && Clock::now() < give_up) {
    peak = std::max(peak, server.rss_kib());
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // a sampling interval, not a wait for anything
  }
  const ProcessResult result = server.wait();
  const auto exited = Clock::now();
  viewer.send(SIGCONT);
  viewer.send(SIGTERM);
  viewer.wait(std::chrono::seconds(5));
  const ProcessResult twin_result = twin.wait();
  ASSERT_EQ(result.exit_code, 0) << result.err;
  ASSERT_EQ(twin_result.exit_code, 0) << twin_result.err;
  const double wall = stats_of(stats)["wall_time"].get<double>(), twin_wall = stats_of(twin_stats)["wall_time"].get<double>();
  const double ending = std::chrono::duration<double>(exited - resumed).count() - wall;
  RecordProperty("wall_time", std::to_string(wall));
  RecordProperty("twin_wall_time", std::to_string(twin_wall));
  RecordProperty("ending", std::to_string(ending));
  RecordProperty("rss_growth_kib", std::to_string(peak - early));
  // Paced at real time: 3 s of steps at least, whoever watches.
  EXPECT_GE(wall, 3.0 - 0.02);
  // Not held up by the frozen observers: a run that waited for them would wait for good once
  // their sockets were full (they never drain), or, with a time-out per write, lose that time
  // at each of its ~90 snapshots; side by side with its twin, which no observer holds up, it
  // may differ only by how the machine shared itself out between the two (a few ms when both
  // keep real time, a tenth when the machine is too busy for that).
  EXPECT_LT(wall, twin_wall * 1.1 + 0.2) << "the twin watched by an observer that reads took " << twin_wall << " s";
  // The end waits at most its linger for them: from the end of the steps (the run's wall time
  // after the resume) to the exit is the linger and the process ending.
  EXPECT_LT(ending, 2.0) << "the server ended " << ending << " s after its last step";
  EXPECT_LT(peak - early, 16 * 1024) << "resident memory grew from " << early << " to " << peak << " KiB";
  // Both frozen observers were sent fewer snapshots, and told the server nothing.
  EXPECT_NE(result.err.find("observer test (127.0.0.1:"), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("did not take the last frames (frozen?)"), std::string::npos) << result.err;
}

TEST(LiveObservers, TheControlChannelPausesStepsResumesAndStops) {
  const std::string config = unicycles("controlled", 3, 100);
  const std::string stats = temp_path("controlled.json");
  LiveServer server(config, {"--paused", "--stats", stats, "--quiet"});
  EXPECT_EQ(server.control("status"), "ok step=0 time=0 state=paused speed=max rtf=0.000 observers=0");
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(status_field(server.control("status"), "step"), 0u);  // paused means paused
  EXPECT_EQ(server.control("step 25").rfind("ok ", 0), 0u);
  const std::string stepped = server.status_until([](const std::string& s) { return s.find("state=paused") != std::string::npos; },
                                                  std::chrono::seconds(5));
  EXPECT_EQ(status_field(stepped, "step"), 25u) << stepped;
  EXPECT_NE(server.control("speed 20").find("speed=20"), std::string::npos);
  server.control("resume");
  const std::string running = server.status_until([](const std::string& s) { return status_field(s, "step") > 100; }, std::chrono::seconds(5));
  EXPECT_NE(running.find("state=running"), std::string::npos) << running;
  EXPECT_EQ(server.control("bogus").rfind("error cannot do 'bogus'", 0), 0u);
  EXPECT_NE(server.control("stop").find("state=stopping"), std::string::npos);
  EXPECT_EQ(server.wait().exit_code, 0);
  const nlohmann::json j = stats_of(stats);
  EXPECT_TRUE(j["interrupted"].get<bool>());
  // Paced at 20x from step 25 on: the time paused does not count.
  EXPECT_LT(j["wall_time"].get<double>(), static_cast<double>(j["steps"].get<int>()) * 0.01 / 20 + 0.5);
}

TEST(LiveObservers, ATokenKeepsStrangersOut) {
  const std::string config = unicycles("guarded", 2, 100);
  LiveServer server(config, {"--paused", "--token", "s3cret", "--quiet"});
  EXPECT_EQ(server.control("pause"), "error this server requires a token: send 'token T' first");
  {
    Peer p(server.port());
    p.send(std::string("token wrong\n"));
    EXPECT_EQ(p.read_line(), "error wrong token");
  }
  {
    Peer p(server.port());
    p.send(std::string("token s3cret\nstop\n"));
    EXPECT_EQ(p.read_line().rfind("ok ", 0), 0u);
    EXPECT_NE(p.read_line().find("state=stopping"), std::string::npos);
  }
  EXPECT_EQ(server.wait().exit_code, 0);
}

TEST(LiveObservers, AnObserverWithoutTheTokenIsRefused) {
  const std::string config = unicycles("guarded2", 2, 100);
  LiveServer server(config, {"--paused", "--token", "s3cret", "--quiet"});
  viewer::Scene scene;
  viewer::ObserverClient client(scene, "127.0.0.1", static_cast<quint16>(server.port()), "");
  QString why;
  QObject::connect(&client, &viewer::ObserverClient::ended, [&](const QString& reason, bool) { why = reason; });
  client.start();
  ASSERT_TRUE(process_until([&] { return !why.isEmpty(); }, std::chrono::seconds(5)));
  EXPECT_EQ(why.toStdString(), "this server requires a token");
  EXPECT_FALSE(scene.has_world());
  Peer p(server.port());
  p.send(std::string("token s3cret\nstop\n"));
  p.read_line();
  EXPECT_EQ(server.wait().exit_code, 0);
}
