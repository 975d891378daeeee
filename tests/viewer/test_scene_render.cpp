// The viewer draws a known world where its coordinates say: agents, links only between agents
// within range (by the range stage's rule), message flashes in the delivered and dropped
// colours that fade, trails, published drawings and their layer toggles. Pixels are read from
// the image the viewer's own painter renders.
#include "scene_painter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace ascari;
using namespace ascari::viewer;

namespace {

// Three unicycles: a and b 5 m apart (in range of 6 m), c 20 m above a (out of range).
observer::World three_agents(std::vector<observer::Setting> range = {}) {
  observer::World w;
  w.time_step = 0.01;
  w.behaviors = {{"unicycle", {"x", "y", "theta"}, {"v", "w"}}};
  for (const char* name : {"a", "b", "c"}) w.agents.push_back({name, 0, 6.0, "", false, {}});
  w.channel = {{"range", std::move(range)}};
  return w;
}

observer::Snapshot at(std::vector<double> states, double time = 1) {
  observer::Snapshot s;
  s.time = time;
  s.states = std::move(states);
  s.commands.assign(6, 0);
  return s;
}

const std::vector<double> placed = {0, 0, 0, 5, 0, 0, 0, 20, 0};

// 20 px per metre, (2.5, 10) in the middle of 400 x 600: a at (150, 500), b at (250, 500),
// c at (150, 100).
ViewTransform view() {
  ViewTransform v;
  v.scale = 20;
  v.cx = 2.5;
  v.cy = 10;
  v.width = 400;
  v.height = 600;
  return v;
}

// Only what a check looks at: agents, plus the layers asked for.
PaintOptions only(std::initializer_list<Layer> layers, double now = 0) {
  PaintOptions o;
  for (Layer l : all_layers) o.layers.set(l, false);
  for (Layer l : layers) o.layers.set(l, true);
  o.now = now;
  return o;
}

// Antialiased edges blend: a pixel is "of" a colour when every channel is within `tolerance`.
bool near(QColor got, QColor want, int tolerance = 30) {
  return std::abs(got.red() - want.red()) <= tolerance && std::abs(got.green() - want.green()) <= tolerance &&
         std::abs(got.blue() - want.blue()) <= tolerance;
}

::testing::AssertionResult pixel_is(const QImage& image, int x, int y, QColor want) {
  const QColor got = image.pixelColor(x, y);
  if (near(got, want)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "pixel (" << x << ", " << y << ") is " << got.name().toStdString() << ", expected "
                                       << want.name().toStdString();
}

// A thin line may fall between two rows of pixels: one of the 3 x 3 around (x, y) will do.
::testing::AssertionResult line_at(const QImage& image, int x, int y, QColor want) {
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx)
      if (near(image.pixelColor(x + dx, y + dy), want)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "no pixel around (" << x << ", " << y << ") is " << want.name().toStdString() << " (the middle one is "
                                       << image.pixelColor(x, y).name().toStdString() << ")";
}

}  // namespace

TEST(ViewerRender, AgentsAreWhereTheirCoordinatesSay) {
  Scene scene;
  scene.set_world(three_agents());
  scene.update(at(placed), 100, 0);
  const QImage image = render_scene(scene, view(), only({}));
  const QColor agent = colors::behavior(0);
  EXPECT_TRUE(pixel_is(image, 152, 500, agent));
  EXPECT_TRUE(pixel_is(image, 252, 500, agent));
  EXPECT_TRUE(pixel_is(image, 152, 100, agent));
  // Nowhere else: every pixel of the agents' colour is within 12 px of an agent.
  for (int y = 0; y < image.height(); ++y)
    for (int x = 0; x < image.width(); ++x)
      if (near(image.pixelColor(x, y), agent, 8)) {
        const bool by_one = std::hypot(x - 150, y - 500) < 12 || std::hypot(x - 250, y - 500) < 12 || std::hypot(x - 150, y - 100) < 12;
        ASSERT_TRUE(by_one) << "an agent's colour at (" << x << ", " << y << ")";
      }
}

TEST(ViewerRender, HeadingTurnsTheAgentsShape) {
  Scene scene;
  scene.set_world(three_agents());
  scene.update(at({0, 0, 0, 5, 0, M_PI / 2, 0, 20, 0}), 1, 0);
  const QImage image = render_scene(scene, view(), only({}));
  // The dart's nose reaches 9 px ahead: right of a (theta 0), above b (theta pi/2); it is 4 px
  // wide 4 px ahead.
  EXPECT_TRUE(pixel_is(image, 154, 500, colors::behavior(0)));
  EXPECT_TRUE(pixel_is(image, 150, 494, colors::background));
  EXPECT_TRUE(pixel_is(image, 250, 496, colors::behavior(0)));
  EXPECT_TRUE(pixel_is(image, 256, 500, colors::background));
}

TEST(ViewerRender, ObstaclesWhereTheConfigPutsThem) {
  // A square block from (5, 5) to (7, 7) and a wall from (0, 15) to (5, 15).
  Scene scene;
  observer::World w = three_agents();
  w.obstacles = {{{{5, 5}, {7, 5}, {7, 7}, {5, 7}}, true}, {{{0, 15}, {5, 15}}, false}};
  scene.set_world(w);
  scene.update(at(placed), 1, 0);
  const QImage image = render_scene(scene, view(), only({Layer::obstacles}));
  EXPECT_TRUE(pixel_is(image, 270, 380, colors::obstacle_fill));  // (6, 6): inside the block
  EXPECT_TRUE(pixel_is(image, 200, 200, colors::obstacle));       // (2.5, 15): on the wall
  EXPECT_TRUE(pixel_is(image, 200, 220, colors::background));     // (2.5, 14): beside it
  const QImage hidden = render_scene(scene, view(), only({}));
  EXPECT_TRUE(pixel_is(hidden, 270, 380, colors::background));
  w.obstacles = {{{{5, 5}, {7, 5}}, true}};  // a polygon of two corners
  EXPECT_THROW(scene.set_world(w), observer::ProtocolError);
}

TEST(ViewerRender, LinksOnlyWithinRange) {
  Scene scene;
  scene.set_world(three_agents());
  scene.update(at(placed), 1, 0);
  const QImage image = render_scene(scene, view(), only({Layer::links}));
  EXPECT_TRUE(line_at(image, 200, 500, colors::link));         // a-b: 5 m <= 6 m
  EXPECT_TRUE(pixel_is(image, 150, 300, colors::background));  // a-c: 20 m > 6 m
  const std::vector<Link> links = scene.links();
  ASSERT_EQ(links.size(), 1u);
  EXPECT_EQ(links[0].a, 0u);
  EXPECT_EQ(links[0].b, 1u);
  EXPECT_TRUE(links[0].a_hears_b && links[0].b_hears_a);
}

TEST(ViewerRender, LinksFollowTheRangeStagesRule) {
  // b's circle is 4 m: under `sender`, a (6 m) reaches b but b does not reach a.
  const auto links_with = [](std::vector<observer::Setting> area) {
    Scene scene;
    observer::World w = three_agents(std::move(area));
    w.agents[1].radius = 4;
    scene.set_world(w);
    scene.update(at(placed), 1, 0);
    return scene.links();
  };
  std::vector<Link> l = links_with({});
  ASSERT_EQ(l.size(), 1u);
  EXPECT_TRUE(l[0].b_hears_a);
  EXPECT_FALSE(l[0].a_hears_b);
  l = links_with({{"area", "receiver"}});
  ASSERT_EQ(l.size(), 1u);
  EXPECT_TRUE(l[0].a_hears_b);
  EXPECT_FALSE(l[0].b_hears_a);
  EXPECT_TRUE(links_with({{"area", "both"}}).empty());
  l = links_with({{"area", "either"}});
  ASSERT_EQ(l.size(), 1u);
  EXPECT_TRUE(l[0].a_hears_b && l[0].b_hears_a);

  // Without a range stage everyone hears everyone: no links are drawn.
  Scene ideal;
  observer::World w = three_agents();
  w.channel.clear();
  ideal.set_world(w);
  ideal.update(at(placed), 1, 0);
  EXPECT_TRUE(ideal.links().empty());
}

TEST(ViewerRender, LinksFromTheServersFilterTableOverruleTheAreas) {
  // a and b are in range of each other, but the server says only b hears a (a wall, a cut):
  // one dashed link; c, 20 m away, hears a because the server says so.
  Scene scene;
  scene.set_world(three_agents());
  observer::Snapshot s = at(placed);
  s.hearing_known = true;
  s.hearing = {{0, {1, 2}}};
  scene.update(s, 1, 0);
  const std::vector<Link> links = scene.links();
  ASSERT_EQ(links.size(), 2u);
  EXPECT_EQ(links[0].a, 0u);
  EXPECT_EQ(links[0].b, 1u);
  EXPECT_TRUE(links[0].b_hears_a);
  EXPECT_FALSE(links[0].a_hears_b);
  EXPECT_EQ(links[1].b, 2u);
  s.hearing = {{0, {1}}, {1, {0}}};
  scene.update(s, 2, 0);
  ASSERT_EQ(scene.links().size(), 1u);
  EXPECT_TRUE(scene.links()[0].a_hears_b && scene.links()[0].b_hears_a);
  s.hearing = {};  // nobody sent lately, or everyone hears everyone
  scene.update(s, 3, 0);
  EXPECT_TRUE(scene.links().empty());
  s.hearing = {{0, {7}}};
  EXPECT_THROW(scene.update(s, 4, 0), observer::ProtocolError);
}

TEST(ViewerRender, MessagesFlashDeliveredAndDroppedThenFade) {
  Scene scene;
  scene.set_world(three_agents());
  observer::Snapshot s = at(placed);
  s.names = {"beacon", "random loss"};
  s.events = {{observer::Event::Kind::sent, 0, 0, 0, -1, 0},
              {observer::Event::Kind::delivered, 0, 1, 0, -1, 0},
              {observer::Event::Kind::dropped, 0, 2, 0, 1, 1}};
  scene.update(s, 1, 100.0);
  ASSERT_EQ(scene.flashes().size(), 2u);  // a `sent` makes no flash
  const QImage fresh = render_scene(scene, view(), only({Layer::links, Layer::messages}, 100.0));
  EXPECT_TRUE(pixel_is(fresh, 200, 500, colors::delivered));  // over the a-b link
  EXPECT_TRUE(pixel_is(fresh, 150, 300, colors::dropped));    // a to c, out of range
  EXPECT_TRUE(pixel_is(fresh, 153, 103, colors::dropped));    // the cross where it did not arrive
  EXPECT_FALSE(near(colors::delivered, colors::dropped, 60));

  // Half-way through its life a flash is paler; after it, gone.
  const QImage fading = render_scene(scene, view(), only({Layer::messages}, 100.0 + scene.flash_seconds / 2));
  EXPECT_FALSE(pixel_is(fading, 150, 300, colors::dropped));
  EXPECT_FALSE(pixel_is(fading, 150, 300, colors::background));
  scene.expire_flashes(100.0 + scene.flash_seconds + 0.01);
  EXPECT_TRUE(scene.flashes().empty());
  const QImage later = render_scene(scene, view(), only({Layer::messages}, 100.0 + scene.flash_seconds + 0.01));
  EXPECT_TRUE(pixel_is(later, 150, 300, colors::background));
}

TEST(ViewerRender, TrailsFollowTheAgents) {
  Scene scene;
  scene.set_world(three_agents());
  scene.update(at(placed, 1), 1, 0);
  scene.update(at({0, 5, 0, 5, 0, 0, 0, 20, 0}, 2), 2, 0);  // a moved 5 m up
  ASSERT_EQ(scene.trail(0).size(), 2u);
  EXPECT_EQ(scene.trail(1).size(), 1u);  // b stood still: one point
  const QImage image = render_scene(scene, view(), only({Layer::trails}));
  // Half-way up, a pale blue line; nothing beside it.
  const QColor trail = image.pixelColor(150, 450);
  EXPECT_LT(trail.red(), colors::background.red() - 30);
  EXPECT_GT(trail.blue(), trail.red());
  EXPECT_TRUE(pixel_is(image, 200, 450, colors::background));

  // Older than trail_seconds is forgotten.
  scene.trail_seconds = 0.5;
  scene.update(at({0, 6, 0, 5, 0, 0, 0, 20, 0}, 3), 3, 0);
  EXPECT_EQ(scene.trail(0).size(), 1u);
}

TEST(ViewerRender, PublishedDrawingsAndTheirLayerToggles) {
  Scene scene;
  scene.set_world(three_agents());
  scene.update(at(placed), 1, 0);
  Drawings d;
  d.layer("zone").polygon({{6, 4}, {9, 4}, {9, 7}, {6, 7}}, Color{200, 0, 200}, true);
  d.layer("labels").text({0, 10}, "depot", Color{0, 0, 0});
  observer::DrawingSet set;
  for (const Drawing& l : d.layers()) set.layers.push_back({1, l.name(), l.shapes()});
  scene.set_drawings(set);
  EXPECT_EQ(scene.drawing_layers(), (std::vector<std::string>{"zone", "labels"}));
  PaintOptions o = only({Layer::drawings});
  // The square's middle, (7.5, 5.5) m, is (300, 390) px.
  EXPECT_TRUE(pixel_is(render_scene(scene, view(), o), 300, 390, QColor(200, 0, 200)));
  o.layers.hidden_drawings.insert("zone");
  EXPECT_TRUE(pixel_is(render_scene(scene, view(), o), 300, 390, colors::background));

  // A layer of an agent the world does not have is refused.
  set.layers[0].agent = 9;
  EXPECT_THROW(scene.set_drawings(set), observer::ProtocolError);
}

TEST(ViewerRender, BoundsAndFitAll) {
  Scene scene;
  observer::World w = three_agents();
  w.bounds = {-10, -10, 10, 30};
  scene.set_world(w);
  scene.update(at(placed), 1, 0);
  const ViewTransform v = ViewTransform::fit(*scene.extent(), 400, 600);
  EXPECT_DOUBLE_EQ(v.cx, 0);
  EXPECT_DOUBLE_EQ(v.cy, 10);
  // 20 m x 40 m with an 8% margin each side, in 400 x 600: height decides.
  EXPECT_NEAR(v.scale, 600 / (40 * 1.16), 1e-9);
  const QImage image = render_scene(scene, v, only({Layer::bounds}));
  const QPointF corner = v.to_screen(-10, 30);
  EXPECT_TRUE(line_at(image, static_cast<int>(corner.x()) + 20, static_cast<int>(corner.y()), colors::bounds));
  EXPECT_TRUE(pixel_is(image, static_cast<int>(corner.x()) + 20, static_cast<int>(corner.y()) + 10, colors::background));
  // Without BOUNDS: the box around the positions seen.
  Scene open;
  open.set_world(three_agents());
  open.update(at(placed), 1, 0);
  const Extent e = *open.extent();
  EXPECT_EQ(e.xmin, 0);
  EXPECT_EQ(e.xmax, 5);
  EXPECT_EQ(e.ymax, 20);
}

TEST(ViewerRender, ClickFindsTheNearestAgent) {
  Scene scene;
  scene.set_world(three_agents());
  scene.update(at(placed), 1, 0);
  EXPECT_EQ(scene.agent_at(4.6, 0.2, 0.6), std::optional<std::size_t>(1));
  EXPECT_EQ(scene.agent_at(2.5, 0, 0.6), std::nullopt);
}

TEST(ViewerRender, StatesThatDoNotFitTheWorldAreRefused) {
  Scene scene;
  scene.set_world(three_agents());
  EXPECT_THROW(scene.update(at({0, 0, 0}), 1, 0), observer::ProtocolError);
  observer::Snapshot s = at(placed);
  s.events = {{observer::Event::Kind::delivered, 0, 7, 0, -1, 0}};
  s.names = {"t"};
  EXPECT_THROW(scene.update(s, 1, 0), observer::ProtocolError);
  observer::World w = three_agents();
  w.agents[0].behavior = 3;
  EXPECT_THROW(scene.set_world(w), observer::ProtocolError);
}
