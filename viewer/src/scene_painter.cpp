#include "scene_painter.hpp"

#include <QFont>
#include <QFontMetricsF>
#include <QPainterPath>
#include <QPolygonF>

#include <algorithm>
#include <cmath>

namespace ascari::viewer {

namespace {

constexpr std::array<const char*, all_layers.size()> layer_names = {"grid",  "bounds",   "obstacles", "trails",   "areas",
                                                                    "links", "messages", "names",     "drawings", "hud"};

// 1, 2, 5 times a power of ten: the smallest such length at least `at_least` long.
double nice_length(double at_least) {
  const double decade = std::pow(10.0, std::floor(std::log10(at_least)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * decade >= at_least) return m * decade;
  return 10 * decade;
}

QString length_text(double metres) {
  if (metres >= 1000) return QString::number(metres / 1000, 'g', 3) + " km";
  if (metres >= 1) return QString::number(metres, 'g', 3) + " m";
  return QString::number(metres * 100, 'g', 3) + " cm";
}

QColor with_alpha(QColor c, int alpha) {
  c.setAlpha(std::clamp(alpha, 0, 255));
  return c;
}

QColor to_qcolor(const Color& c) { return QColor(c.r, c.g, c.b, c.a); }

QFont font(double pixels, bool bold = false) {
  QFont f("DejaVu Sans");
  f.setPixelSize(std::max(1, static_cast<int>(std::lround(pixels))));
  f.setBold(bold);
  return f;
}

void paint_grid(QPainter& p, const ViewTransform& v) {
  const double step = nice_length(60 / v.scale);
  const Point low = v.to_world({0, static_cast<double>(v.height)}), high = v.to_world({static_cast<double>(v.width), 0});
  p.setPen(QPen(colors::grid, 1));
  for (double x = std::ceil(low.x / step) * step; x <= high.x; x += step) p.drawLine(v.to_screen(x, low.y), v.to_screen(x, high.y));
  for (double y = std::ceil(low.y / step) * step; y <= high.y; y += step) p.drawLine(v.to_screen(low.x, y), v.to_screen(high.x, y));
  // The axes a little darker, to place the origin.
  p.setPen(QPen(colors::grid.darker(125), 1));
  if (low.x <= 0 && 0 <= high.x) p.drawLine(v.to_screen(0, low.y), v.to_screen(0, high.y));
  if (low.y <= 0 && 0 <= high.y) p.drawLine(v.to_screen(low.x, 0), v.to_screen(high.x, 0));
}

void paint_bounds(QPainter& p, const Scene& s, const ViewTransform& v) {
  const std::optional<Extent> e = s.extent();
  if (!e) return;
  // The world's BOUNDS solid; without them, the box around what the agents covered, dashed.
  p.setPen(QPen(colors::bounds, 1.5, s.world().bounds.empty() ? Qt::DashLine : Qt::SolidLine));
  p.setBrush(Qt::NoBrush);
  p.drawRect(QRectF(v.to_screen(e->xmin, e->ymax), v.to_screen(e->xmax, e->ymin)));
}

// The world's OBSTACLES, as the line_of_sight channel sees them: polygons filled, walls as lines.
void paint_obstacles(QPainter& p, const Scene& s, const ViewTransform& v) {
  p.setPen(QPen(colors::obstacle, 2, Qt::SolidLine, Qt::FlatCap, Qt::MiterJoin));
  for (const observer::Obstacle& o : s.world().obstacles) {
    QPolygonF points;
    for (const Point& q : o.points) points << v.to_screen(q.x, q.y);
    if (o.closed) {
      p.setBrush(colors::obstacle_fill);
      p.drawPolygon(points);
    } else {
      p.setBrush(Qt::NoBrush);
      p.drawPolyline(points);
    }
  }
}

// Outlines only: a thousand translucent fills cost more than the rest of a frame. The
// selected agent's area is filled, to stand out.
void paint_areas(QPainter& p, const Scene& s, const ViewTransform& v, std::optional<std::size_t> selected) {
  const QRectF screen(0, 0, v.width, v.height);
  for (std::size_t i = 0; i < s.world().agents.size(); ++i) {
    const double r = s.world().agents[i].radius * v.scale;
    const std::optional<Pose> pose = s.pose(i);
    if (!pose || !std::isfinite(r)) continue;
    const QPointF at = v.to_screen(pose->x, pose->y);
    if (!screen.intersects(QRectF(at.x() - r, at.y() - r, 2 * r, 2 * r))) continue;
    const QColor c = colors::behavior(s.world().agents[i].behavior);
    p.setPen(QPen(with_alpha(c, 120), 1));
    p.setBrush(selected == i ? QBrush(with_alpha(c, 40)) : QBrush(Qt::NoBrush));
    p.drawEllipse(at, r, r);
  }
}

void paint_trails(QPainter& p, const Scene& s, const ViewTransform& v) {
  p.setBrush(Qt::NoBrush);
  QPolygonF line;
  for (std::size_t i = 0; i < s.world().agents.size(); ++i) {
    const std::deque<Point>& t = s.trail(i);
    if (t.size() < 2) continue;
    // Points closer than 2 px to the last one drawn add nothing visible.
    line.clear();
    for (const Point& q : t) {
      const QPointF at = v.to_screen(q.x, q.y);
      if (line.isEmpty() || std::abs(at.x() - line.back().x()) + std::abs(at.y() - line.back().y()) >= 2) line << at;
    }
    if (line.size() < 2) continue;
    p.setPen(QPen(with_alpha(colors::behavior(s.world().agents[i].behavior), 120), 1.5));
    p.drawPolyline(line);
  }
}

void paint_links(QPainter& p, const Scene& s, const ViewTransform& v) {
  // Solid when both hear each other, dashed when only one does; each kind in one call.
  QVector<QLineF> both, one_way;
  for (const Link& l : s.links()) {
    const Pose a = *s.pose(l.a), b = *s.pose(l.b);
    (l.a_hears_b && l.b_hears_a ? both : one_way) << QLineF(v.to_screen(a.x, a.y), v.to_screen(b.x, b.y));
  }
  p.setPen(QPen(colors::link, 2, Qt::SolidLine));
  p.drawLines(both);
  p.setPen(QPen(colors::link, 2, Qt::DashLine));
  p.drawLines(one_way);
}

void paint_flashes(QPainter& p, const Scene& s, const ViewTransform& v, double now) {
  for (const Flash& f : s.flashes()) {
    const std::optional<Pose> from = s.pose(f.sender), to = s.pose(f.receiver);
    if (!from || !to) continue;
    const double age = std::clamp((now - f.born) / s.flash_seconds, 0.0, 1.0);
    const bool dropped = f.kind == observer::Event::Kind::dropped;
    const QColor c = with_alpha(dropped ? colors::dropped : colors::delivered, static_cast<int>(255 * (1 - age)));
    p.setPen(QPen(c, 3, Qt::SolidLine, Qt::RoundCap));
    const QPointF a = v.to_screen(from->x, from->y), b = v.to_screen(to->x, to->y);
    p.drawLine(a, b);
    if (dropped) {  // a cross where it did not arrive
      p.drawLine(b + QPointF(-5, -5), b + QPointF(5, 5));
      p.drawLine(b + QPointF(-5, 5), b + QPointF(5, -5));
    }
  }
}

void paint_drawings(QPainter& p, const Scene& s, const ViewTransform& v, const LayerSet& layers) {
  for (const observer::Layer& layer : s.drawings().layers) {
    if (layers.hidden_drawings.count(layer.name)) continue;
    for (const Shape& shape : layer.shapes) {
      const QColor c = to_qcolor(shape.color);
      QPolygonF points;
      for (const Point& q : shape.points) points << v.to_screen(q.x, q.y);
      p.setPen(QPen(c, shape.size, Qt::SolidLine, Qt::RoundCap, Qt::RoundJoin));
      p.setBrush(shape.filled ? QBrush(c) : QBrush(Qt::NoBrush));
      switch (shape.kind) {
        case Shape::Kind::points:
          p.setPen(Qt::NoPen);
          p.setBrush(c);
          for (const QPointF& q : points) p.drawEllipse(q, shape.size / 2, shape.size / 2);
          break;
        case Shape::Kind::polyline: p.drawPolyline(points); break;
        case Shape::Kind::polygon: p.drawPolygon(points); break;
        case Shape::Kind::circle: p.drawEllipse(points.front(), shape.radius * v.scale, shape.radius * v.scale); break;
        case Shape::Kind::text:
          p.setFont(font(shape.size));
          p.drawText(points.front(), QString::fromStdString(shape.text));
          break;
      }
    }
  }
}

// Names are drawn while at most this many agents are in view: more would be unreadable (zoom
// in to see them) and cost more than the rest of the frame.
constexpr std::size_t max_names = 150;

void paint_agents(QPainter& p, const Scene& s, const ViewTransform& v, const PaintOptions& o) {
  const std::vector<std::uint32_t>& frozen = s.snapshot().frozen;
  p.setFont(font(11));
  const QRectF screen(0, 0, v.width, v.height);
  std::size_t in_view = 0;
  for (std::size_t i = 0; i < s.world().agents.size(); ++i)
    if (const std::optional<Pose> pose = s.pose(i)) in_view += screen.contains(v.to_screen(pose->x, pose->y)) ? 1 : 0;
  const bool names = o.layers[Layer::names] && in_view <= max_names;
  for (std::size_t i = 0; i < s.world().agents.size(); ++i) {
    const std::optional<Pose> pose = s.pose(i);
    if (!pose) continue;
    const bool is_frozen = std::find(frozen.begin(), frozen.end(), i) != frozen.end();
    const QColor c = is_frozen ? colors::frozen : colors::behavior(s.world().agents[i].behavior);
    const QPointF at = v.to_screen(pose->x, pose->y);
    p.setPen(QPen(c.darker(160), 1));
    p.setBrush(c);
    if (pose->theta) {
      // A dart pointing along theta (screen y points down, hence the minus).
      const double t = *pose->theta, ct = std::cos(t), st = -std::sin(t);
      const auto point = [&](double along, double across) { return at + QPointF(along * ct - across * st, along * st + across * ct); };
      p.drawPolygon(QPolygonF({point(9, 0), point(-6, 6), point(-3, 0), point(-6, -6)}));
    } else {
      p.drawEllipse(at, 5, 5);
    }
    if (o.selected == i) {
      p.setPen(QPen(Qt::black, 2));
      p.setBrush(Qt::NoBrush);
      p.drawEllipse(at, 13, 13);
    }
    if (names || (o.layers[Layer::names] && o.selected == i)) {
      p.setPen(c.darker(150));
      p.drawText(at + QPointF(10, -8), QString::fromStdString(s.world().agents[i].name));
    }
  }
}

QString rtf_text(double x) { return x >= 100 ? QString::number(x, 'f', 0) : QString::number(x, 'f', x >= 10 ? 1 : 2); }

void paint_hud(QPainter& p, const Scene& s, const ViewTransform& v, const PaintOptions& o) {
  const observer::Snapshot& snap = s.snapshot();
  QStringList lines;
  lines << QString("t = %1 s    step %2").arg(snap.time, 0, 'f', 3).arg(s.step());
  QString speed = snap.paused ? "paused" : rtf_text(snap.rtf) + "\u00d7 real time";
  if (!snap.paused && snap.speed > 0 && std::abs(snap.rtf - snap.speed) > 0.05 * snap.speed)
    speed += "  (asked " + rtf_text(snap.speed) + "\u00d7)";
  if (!snap.paused && snap.speed == 0) speed += "  (as fast as it goes)";
  lines << speed;
  if (!o.caption.isEmpty()) lines << o.caption;
  p.setFont(font(12));
  const QFontMetricsF m(p.font());
  double width = 0;
  for (const QString& l : lines) width = std::max(width, m.horizontalAdvance(l));
  const QRectF box(8, 8, width + 16, lines.size() * m.height() + 10);
  p.setPen(Qt::NoPen);
  p.setBrush(QColor(255, 255, 255, 215));
  p.drawRoundedRect(box, 4, 4);
  p.setPen(QColor(30, 30, 30));
  for (int k = 0; k < lines.size(); ++k) p.drawText(QPointF(16, 13 + m.ascent() + k * m.height()), lines[k]);

  // Scale bar, bottom left: a round length about 100 pixels long.
  const double metres = nice_length(100 / v.scale);
  const double px = metres * v.scale;
  const QPointF left(16, v.height - 18.0);
  p.setPen(QPen(QColor(30, 30, 30), 2));
  p.drawLine(left, left + QPointF(px, 0));
  p.drawLine(left + QPointF(0, -5), left + QPointF(0, 5));
  p.drawLine(left + QPointF(px, -5), left + QPointF(px, 5));
  p.setFont(font(11));
  p.drawText(left + QPointF(px + 8, 4), length_text(metres));
}

}  // namespace

const char* layer_name(Layer layer) { return layer_names[static_cast<std::size_t>(layer)]; }

std::optional<Layer> layer_named(const std::string& name) {
  for (Layer l : all_layers)
    if (name == layer_name(l)) return l;
  return std::nullopt;
}

ViewTransform ViewTransform::fit(const Extent& e, int width, int height) {
  ViewTransform v;
  v.width = width;
  v.height = height;
  v.cx = (e.xmin + e.xmax) / 2;
  v.cy = (e.ymin + e.ymax) / 2;
  // A margin of 8% on each side; ten metres across around a single point.
  double w = e.xmax - e.xmin, h = e.ymax - e.ymin;
  if (std::max(w, h) < 1e-6) w = h = 10;
  v.scale = std::min(width / (std::max(w, 1e-9) * 1.16), height / (std::max(h, 1e-9) * 1.16));
  return v;
}

QColor colors::behavior(std::size_t index) {
  static const std::array<QColor, 8> palette = {QColor(31, 119, 180), QColor(255, 127, 14), QColor(148, 103, 189), QColor(140, 86, 75),
                                                QColor(227, 119, 194), QColor(188, 189, 34), QColor(23, 190, 207), QColor(100, 100, 100)};
  return palette[index % palette.size()];
}

void paint_scene(QPainter& p, const Scene& s, const ViewTransform& v, const PaintOptions& o) {
  p.setRenderHint(QPainter::Antialiasing);
  p.setRenderHint(QPainter::TextAntialiasing);
  p.fillRect(QRectF(0, 0, v.width, v.height), colors::background);
  const LayerSet& l = o.layers;
  if (l[Layer::grid]) paint_grid(p, v);
  if (!s.has_world()) return;
  if (l[Layer::bounds]) paint_bounds(p, s, v);
  if (l[Layer::obstacles]) paint_obstacles(p, s, v);
  if (s.has_state()) {
    if (l[Layer::areas]) paint_areas(p, s, v, o.selected);
    if (l[Layer::trails]) paint_trails(p, s, v);
    if (l[Layer::links]) paint_links(p, s, v);
  }
  if (l[Layer::drawings]) paint_drawings(p, s, v, l);
  if (s.has_state()) {
    if (l[Layer::messages]) paint_flashes(p, s, v, o.now);
    paint_agents(p, s, v, o);
    if (l[Layer::hud]) paint_hud(p, s, v, o);
  }
}

QImage render_scene(const Scene& scene, const ViewTransform& view, const PaintOptions& options) {
  QImage image(view.width, view.height, QImage::Format_RGB32);
  QPainter painter(&image);
  paint_scene(painter, scene, view, options);
  return image;
}

}  // namespace ascari::viewer
