#include "rapidadapt/world/render.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rapidadapt {
namespace {

struct Color {
  std::uint8_t r, g, b;
};

constexpr Color kBackground{250, 250, 250}, kWall{30, 30, 30}, kObstacle{110, 110, 110},
    kWanderer{235, 140, 40}, kTrail{150, 170, 220}, kNear{220, 40, 40}, kFar{60, 170, 80},
    kRobot{40, 80, 200}, kHeading{255, 255, 255}, kTouch{230, 0, 0}, kJunction{250, 240, 190},
    kTurn{215, 230, 250}, kGoal{210, 240, 210};

class Canvas {
 public:
  Canvas(const Arena& a, const RenderOptions& o) : arena_(a), opt_(o) {
    img_.width = int(std::ceil((a.xmax - a.xmin) * o.scale)) + 2 * o.margin;
    img_.height = int(std::ceil((a.ymax - a.ymin) * o.scale)) + 2 * o.margin;
    img_.rgb.assign(std::size_t(img_.width) * img_.height * 3, 0);
    for (std::size_t i = 0; i < img_.rgb.size(); i += 3)
      img_.rgb[i] = kBackground.r, img_.rgb[i + 1] = kBackground.g, img_.rgb[i + 2] = kBackground.b;
  }

  double px(double x) const { return opt_.margin + (x - arena_.xmin) * opt_.scale; }
  double py(double y) const { return opt_.margin + (arena_.ymax - y) * opt_.scale; }

  void dot(int x, int y, Color c) {
    if (x < 0 || y < 0 || x >= img_.width || y >= img_.height) return;
    std::uint8_t* p = &img_.rgb[(std::size_t(y) * img_.width + x) * 3];
    p[0] = c.r, p[1] = c.g, p[2] = c.b;
  }

  // A line of the given thickness in pixels, between world points; only its part on the image
  // (plus the thickness) is drawn, so a point far outside costs nothing and cannot overflow.
  void line(Point a, Point b, Color c, int thickness = 1) {
    double x0 = px(a.x), y0 = py(a.y), x1 = px(b.x), y1 = py(b.y);
    if (!clip(x0, y0, x1, y1, thickness)) return;
    const int n = std::max(1, int(std::ceil(std::max(std::abs(x1 - x0), std::abs(y1 - y0)))));
    const int lo = -(thickness - 1) / 2, hi = thickness / 2;
    for (int i = 0; i <= n; ++i) {
      const double t = double(i) / n;
      const int x = int(std::floor(x0 + t * (x1 - x0))), y = int(std::floor(y0 + t * (y1 - y0)));
      for (int dy = lo; dy <= hi; ++dy)
        for (int dx = lo; dx <= hi; ++dx) dot(x + dx, y + dy, c);
    }
  }

  // Liang-Barsky: cuts the segment to the image grown by the thickness; false when none is left.
  bool clip(double& x0, double& y0, double& x1, double& y1, int thickness) const {
    if (!std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(x1) || !std::isfinite(y1)) return false;
    const double pad = thickness + 1.0;
    const double lo_x = -pad, hi_x = img_.width + pad, lo_y = -pad, hi_y = img_.height + pad;
    const double dx = x1 - x0, dy = y1 - y0;
    double t0 = 0.0, t1 = 1.0;
    const double p[4] = {-dx, dx, -dy, dy}, q[4] = {x0 - lo_x, hi_x - x0, y0 - lo_y, hi_y - y0};
    for (int k = 0; k < 4; ++k) {
      if (p[k] == 0) {
        if (q[k] < 0) return false;
        continue;
      }
      const double t = q[k] / p[k];
      if (p[k] < 0) t0 = std::max(t0, t);
      else t1 = std::min(t1, t);
      if (t0 > t1) return false;
    }
    const double ax = x0 + t0 * dx, ay = y0 + t0 * dy;
    x1 = x0 + t1 * dx, y1 = y0 + t1 * dy;
    x0 = ax, y0 = ay;
    return true;
  }

  // Even-odd scanline fill of a polygon given in world points.
  void fill(const std::vector<Point>& poly, Color c) {
    if (poly.size() < 3) return;
    double top = 1e300, bottom = -1e300;
    for (const auto& p : poly) top = std::min(top, py(p.y)), bottom = std::max(bottom, py(p.y));
    if (!(bottom >= 0 && top <= img_.height)) return;  // off the image (or not finite)
    std::vector<double> xs;
    const int first_row = int(std::max(0.0, std::floor(top))), last_row = int(std::min(img_.height - 1.0, std::ceil(bottom)));
    for (int y = first_row; y <= last_row; ++y) {
      const double yc = y + 0.5;
      xs.clear();
      for (std::size_t i = 0; i < poly.size(); ++i) {
        const double ax = px(poly[i].x), ay = py(poly[i].y);
        const double bx = px(poly[(i + 1) % poly.size()].x), by = py(poly[(i + 1) % poly.size()].y);
        if ((ay <= yc) != (by <= yc)) xs.push_back(ax + (yc - ay) / (by - ay) * (bx - ax));
      }
      std::sort(xs.begin(), xs.end());
      for (std::size_t i = 0; i + 1 < xs.size(); i += 2) {
        // Only the columns on the image (xs may lie far outside it).
        const double first = std::max(std::ceil(xs[i] - 0.5), 0.0), last = std::min(std::floor(xs[i + 1] - 0.5), img_.width - 1.0);
        for (int x = int(first); x <= int(last) && first <= last; ++x) dot(x, y, c);
      }
    }
  }

  void outline(const std::vector<Point>& poly, Color c, int thickness) {
    for (std::size_t i = 0; i < poly.size(); ++i) line(poly[i], poly[(i + 1) % poly.size()], c, thickness);
  }

  Image take() { return std::move(img_); }

 private:
  const Arena& arena_;
  RenderOptions opt_;
  Image img_;
};

std::vector<Point> box(double x0, double y0, double x1, double y1) { return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}; }

}  // namespace

void RenderOptions::validate() const {
  if (!std::isfinite(scale) || !(scale > 0) || scale > 1000)
    throw std::invalid_argument("render: scale must be in (0, 1000] pixels per metre, got " + std::to_string(scale));
  if (margin < 0 || margin > 1000) throw std::invalid_argument("render: margin must be in [0, 1000] pixels");
}

Image render(const World& world, const RenderOptions& options) {
  options.validate();
  const Arena& a = world.arena();
  const double pixels = (a.xmax - a.xmin) * options.scale * (a.ymax - a.ymin) * options.scale;
  if (pixels > 64e6) throw std::invalid_argument("render: the image would have more than 64 million pixels; lower scale");
  Canvas c(a, options);
  if (options.regions)
    for (const auto& r : a.regions)
      c.fill(box(r.xmin, r.ymin, r.xmax, r.ymax),
             r.kind == RegionKind::goal ? kGoal : r.kind == RegionKind::turn ? kTurn : kJunction);
  for (const auto& o : a.obstacles) c.fill(o.outline, kObstacle);
  for (const auto& s : a.walls) c.line(s.a, s.b, kWall, 3);
  const auto geometry = world.geometry();
  const std::size_t first_wanderer = a.static_segments().size();
  const int sides = a.wanderers.empty() ? 0 : int((geometry.size() - first_wanderer) / a.wanderers.size());
  for (std::size_t w = 0; w < a.wanderers.size(); ++w) {
    std::vector<Point> poly;
    for (int k = 0; k < sides; ++k) poly.push_back(geometry[first_wanderer + w * sides + k].a);
    c.fill(poly, kWanderer);
  }
  if (options.trail) {
    const auto trail = world.trail();
    for (std::size_t i = 1; i < trail.size(); ++i) c.line(trail[i - 1], trail[i], kTrail, 2);
  }
  if (options.rays) {
    const auto rays = world.rays();
    for (std::size_t i = 0; i < rays.size(); ++i) {
      const double r = world.ranges()[i];
      const Point end{rays[i].origin.x + r * rays[i].direction.x, rays[i].origin.y + r * rays[i].direction.y};
      c.line(rays[i].origin, end, world.states()[i] == 0 ? kNear : kFar, 1);
    }
  }
  const auto body = world.footprint();
  c.fill(body, kRobot);
  if (world.in_contact()) c.outline(body, kTouch, 2);
  const Pose p = world.pose();
  const double hl = world.config().length / 2;
  c.line({p.x, p.y}, {p.x + hl * std::cos(p.theta), p.y + hl * std::sin(p.theta)}, kHeading, 2);
  return c.take();
}

}  // namespace rapidadapt
