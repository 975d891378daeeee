// How a Scene looks: the world drawn with QPainter through a view transform, layer by layer.
// Sizes of marks (agents, lines, text) are in pixels, so that they stay readable at any zoom;
// communication areas and published circles are in metres.
#pragma once

#include "scene.hpp"

#include <QColor>
#include <QImage>
#include <QPainter>
#include <QPointF>
#include <QString>

#include <array>
#include <optional>
#include <set>
#include <string>

namespace ascari::viewer {

// World to pixels: `scale` pixels per metre, the world point (cx, cy) in the middle of a
// width x height view, y pointing up.
struct ViewTransform {
  double scale = 10;
  double cx = 0, cy = 0;
  int width = 800, height = 600;

  QPointF to_screen(double x, double y) const { return {width / 2.0 + (x - cx) * scale, height / 2.0 - (y - cy) * scale}; }
  Point to_world(QPointF p) const { return {cx + (p.x() - width / 2.0) / scale, cy - (p.y() - height / 2.0) / scale}; }
  // The extent, with a margin, as large as it fits.
  static ViewTransform fit(const Extent& extent, int width, int height);
};

enum class Layer { grid, bounds, obstacles, trails, areas, links, messages, names, drawings, hud };
inline constexpr std::array<Layer, 10> all_layers = {Layer::grid,  Layer::bounds,   Layer::obstacles, Layer::trails,   Layer::areas,
                                                      Layer::links, Layer::messages, Layer::names,     Layer::drawings, Layer::hud};
const char* layer_name(Layer layer);  // "grid", "bounds", ... as --hide takes them
std::optional<Layer> layer_named(const std::string& name);

struct LayerSet {
  std::array<bool, all_layers.size()> shown;
  std::set<std::string> hidden_drawings;  // drawing layers switched off, by name
  LayerSet() { shown.fill(true); }
  bool operator[](Layer l) const { return shown[static_cast<std::size_t>(l)]; }
  void set(Layer l, bool on) { shown[static_cast<std::size_t>(l)] = on; }
};

namespace colors {
QColor behavior(std::size_t index);  // a fixed palette, the same in every viewer
inline const QColor background{250, 250, 246};
inline const QColor grid{226, 226, 220};
inline const QColor bounds{70, 70, 70};
inline const QColor link{110, 130, 165};
inline const QColor obstacle{90, 90, 90};
inline const QColor obstacle_fill{200, 200, 200};
inline const QColor delivered{20, 170, 60};
inline const QColor dropped{225, 20, 30};
inline const QColor frozen{150, 150, 150};
}  // namespace colors

struct PaintOptions {
  LayerSet layers;
  std::optional<std::size_t> selected;
  QString caption;  // under the clock, e.g. where the states come from
  double now = 0;   // wall seconds, for the age of flashes
};

void paint_scene(QPainter& painter, const Scene& scene, const ViewTransform& view, const PaintOptions& options);
QImage render_scene(const Scene& scene, const ViewTransform& view, const PaintOptions& options);

}  // namespace ascari::viewer
