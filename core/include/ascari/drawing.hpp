// Drawings a plugin publishes for the viewers: points, lines, polylines, polygons, circles and
// text, in world coordinates (metres), each with a colour, grouped in named layers that a
// viewer can switch on and off. A control law draws through agent.drawings() (see
// control_law.hpp): static things once in init() (a route, a traffic graph), moving things in
// control() after a clear() of their layer (the current target, a claimed task).
//
//   ascari::Drawing& route = agent.drawings().layer("route");
//   route.polyline(waypoints, ascari::Color{40, 40, 40}, 2);
//   route.text(waypoints.front(), "start");
//
// Widths, point sizes and text sizes are in screen pixels, so that a drawing stays readable at
// any zoom; circle radii are in metres. Publishing costs nothing while no viewer is attached,
// and a drawing that did not change is not sent again.
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace ascari {

struct Color {
  std::uint8_t r = 60, g = 60, b = 60, a = 255;
  bool operator==(const Color&) const = default;
};

struct Point {
  double x = 0, y = 0;
  bool operator==(const Point&) const = default;
};

struct Shape {
  enum class Kind : std::uint8_t { points = 1, polyline = 2, polygon = 3, circle = 4, text = 5 };
  Kind kind = Kind::points;
  std::vector<Point> points;  // points: each one, a dot; polyline, polygon: the vertices; circle: the centre; text: its anchor
  Color color;
  double size = 1;      // pixels: line width, point diameter or text height
  double radius = 0;    // circle, metres
  bool filled = false;  // polygon, circle
  std::string text;
  bool operator==(const Shape&) const = default;
};

// One named layer of shapes.
class Drawing {
public:
  explicit Drawing(std::string name) : name_(std::move(name)) {}

  const std::string& name() const { return name_; }
  const std::vector<Shape>& shapes() const { return shapes_; }
  // Changes whenever the layer does: a viewer is sent a layer again only when it changed.
  std::uint64_t revision() const { return revision_; }

  void clear() { touch().clear(); }
  Drawing& point(Point p, Color c = {}, double size = 5) { return points({p}, c, size); }
  Drawing& points(std::vector<Point> ps, Color c = {}, double size = 5) {
    return shape({Shape::Kind::points, std::move(ps), c, size, 0, false, {}});
  }
  Drawing& line(Point a, Point b, Color c = {}, double width = 1) { return polyline({a, b}, c, width); }
  Drawing& polyline(std::vector<Point> ps, Color c = {}, double width = 1) {
    return shape({Shape::Kind::polyline, std::move(ps), c, width, 0, false, {}});
  }
  Drawing& polygon(std::vector<Point> ps, Color c = {}, bool filled = false, double width = 1) {
    return shape({Shape::Kind::polygon, std::move(ps), c, width, 0, filled, {}});
  }
  Drawing& circle(Point centre, double radius, Color c = {}, bool filled = false, double width = 1) {
    return shape({Shape::Kind::circle, {centre}, c, width, radius, filled, {}});
  }
  Drawing& text(Point anchor, std::string s, Color c = {}, double size = 12) {
    return shape({Shape::Kind::text, {anchor}, c, size, 0, false, std::move(s)});
  }
  Drawing& shape(Shape s) {
    touch().push_back(std::move(s));
    return *this;
  }

private:
  std::vector<Shape>& touch() {
    ++revision_;
    return shapes_;
  }

  std::string name_;
  std::vector<Shape> shapes_;
  std::uint64_t revision_ = 0;
};

// The layers one agent publishes. References returned by layer() stay valid for the agent's
// lifetime, so a law may keep them from init() on.
class Drawings {
public:
  Drawing& layer(std::string_view name) {
    for (Drawing& d : layers_)
      if (d.name() == name) return d;
    return layers_.emplace_back(std::string(name));
  }
  const std::deque<Drawing>& layers() const { return layers_; }
  void clear() {
    for (Drawing& d : layers_) d.clear();
  }
  // Changes whenever any layer changes or a layer is added.
  std::uint64_t revision() const {
    std::uint64_t r = layers_.size();
    for (const Drawing& d : layers_) r += d.revision();
    return r;
  }

private:
  std::deque<Drawing> layers_;
};

}  // namespace ascari
