// What one frame of the viewer costs to paint: N agents on a ring (the bench_observers.sh
// world), with every layer and with each layer alone, at 1000 x 750 px.
// Usage: bench_render [N, default 1000] [FRAMES, default 50]
#include "scene_painter.hpp"

#include <QApplication>

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdlib>

using namespace ascari;
using namespace ascari::viewer;

int main(int argc, char** argv) {
  QApplication app(argc, argv);
  const std::size_t n = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 1000;
  const int frames = argc > 2 ? std::atoi(argv[2]) : 50;
  observer::World w;
  w.behaviors = {{"unicycle", {"x", "y", "theta"}, {"v", "w"}}};
  w.channel = {{"range", {}}};
  observer::Snapshot s;
  for (std::size_t i = 0; i < n; ++i) {
    w.agents.push_back({"robot_" + std::to_string(i), 0, 10, "go_to_goal", false, {}});
    const double a = 2 * M_PI * static_cast<double>(i) / static_cast<double>(n);
    s.states.insert(s.states.end(), {100 * std::cos(a), 100 * std::sin(a), a});
    s.commands.insert(s.commands.end(), {1, 0});
  }
  Scene scene;
  scene.set_world(w);
  for (int k = 0; k < 100; ++k) {  // trails of 100 points
    for (std::size_t i = 0; i < n; ++i) s.states[3 * i] += 0.01;
    s.time = k * 0.1;
    scene.update(s, static_cast<std::uint64_t>(k), 0);
  }
  const ViewTransform view = ViewTransform::fit(*scene.extent(), 1000, 750);
  const auto time_of = [&](const PaintOptions& o) {
    QImage image(1000, 750, QImage::Format_RGB32);
    const auto start = std::chrono::steady_clock::now();
    for (int f = 0; f < frames; ++f) {
      QPainter p(&image);
      paint_scene(p, scene, view, o);
    }
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count() / frames;
  };
  fmt::print("{} agents, {} links; ms per frame:\n", n, scene.links().size());
  fmt::print("  every layer     {:.2f}\n", time_of(PaintOptions{}));
  PaintOptions none;
  for (Layer l : all_layers) none.layers.set(l, false);
  fmt::print("  agents only     {:.2f}\n", time_of(none));
  for (Layer l : all_layers) {
    PaintOptions one = none;
    one.layers.set(l, true);
    fmt::print("  + {:<13} {:.2f}\n", layer_name(l), time_of(one));
  }
}
