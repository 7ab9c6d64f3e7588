// world/limits.hpp: every input class that used to abort inside Box2D (issue 19) is refused
// before Box2D sees it, with a message naming the field, the value and what is allowed.
#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "rapidadapt/world/arena.hpp"
#include "rapidadapt/world/limits.hpp"
#include "rapidadapt/world/render.hpp"
#include "rapidadapt/world/world.hpp"

using namespace rapidadapt;

namespace {

const std::string kBox = R"("walls": [{"polygon": [[0, 0], [6, 0], [6, 6], [0, 6]]}])";
const std::string kStart = R"("start": {"x": 3, "y": 3})";

std::string arena_error(const std::string& fields) {
  try {
    parse_arena("{" + fields + "}", "user.json");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// An arena built in code (not parsed): World itself must refuse what it cannot simulate.
Arena square() {
  Arena a;
  a.name = "square";
  a.xmin = -1, a.ymin = -1, a.xmax = 7, a.ymax = 7;
  a.walls = {{{0, 0}, {6, 0}}, {{6, 0}, {6, 6}}, {{6, 6}, {0, 6}}, {{0, 6}, {0, 0}}};
  a.start = {3, 3, 0};
  return a;
}

template <class F>
std::string error_of(F f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("coordinates beyond the world's size limit are refused (Box2D: position.IsValid)") {
  CHECK(arena_error(kBox + R"(, "start": {"x": 1e39, "y": 1})").find("'start.x': expected a coordinate in [-1000, 1000]") !=
        std::string::npos);
  CHECK(arena_error(R"("walls": [{"segment": [0, 0, 1e39, 1]}], )" + kStart).find("walls[0].segment[2]") != std::string::npos);
  CHECK(arena_error(kBox + R"(, "wanderers": [{"position": [1e39, 1]}], )" + kStart).find("wanderers[0].position[0]") !=
        std::string::npos);
  CHECK(arena_error(kBox + R"(, "bounds": [-1e300, -1e300, 1e300, 1e300], )" + kStart).find("'bounds[0]'") != std::string::npos);
  CHECK(arena_error(kBox + R"(, "obstacles": [{"box": [999.9, 3, 1, 1]}], )" + kStart).find("corners lie within") !=
        std::string::npos);
  CHECK(arena_error(kBox + R"(, "regions": [{"kind": "goal", "box": [0, 0, 1e30, 1]}], )" + kStart).find("regions[0].box[2]") !=
        std::string::npos);
  // At the limit is fine.
  CHECK(arena_error(R"("walls": [{"segment": [-1000, -1000, 1000, 1000]}], )" + kStart) == "");

  Arena far = square();
  far.walls.push_back({{0, 0}, {3.6e7, 1}});
  far.xmax = 4e7;
  CHECK_THROWS_WITH_AS(World{far}, doctest::Contains("[-1000, 1000] metres"), std::invalid_argument);
  far.xmax = 7;
  CHECK_THROWS_WITH_AS(World{far}, doctest::Contains("a wall point (3.6e+07, 1) is outside [-1000, 1000] metres"), std::invalid_argument);
  Arena far_start = square();
  far_start.start.x = 1e39;
  CHECK_THROWS_AS(World{far_start}, std::invalid_argument);
  World w(square());
  CHECK_THROWS_WITH_AS(w.place({1e39, 1, 0}), doctest::Contains("World.place: x and y must be in [-1000, 1000]"),
                       std::invalid_argument);
  CHECK_THROWS_AS(w.place({1, 1, NAN}), std::invalid_argument);
}

TEST_CASE("wanderer radius, speed and count are bounded (Box2D: PolygonShape::Set, ComputeCentroid, time of impact)") {
  for (const char* radius : {"0.001", "1e30", "4e9", "1e300", "0"}) {
    const std::string e = arena_error(kBox + R"(, "wanderers": [{"position": [2, 2], "radius": )" + radius + "}], " + kStart);
    CHECK(e.find("wanderers[0].radius': expected a number in [0.02, 100] metres") != std::string::npos);
  }
  CHECK(arena_error(kBox + R"(, "wanderers": [{"position": [2, 2], "speed": 1e39}], )" + kStart).find("[0, 50] m/s") !=
        std::string::npos);
  Arena a = square();
  a.wanderers.push_back({{2, 2}, 0.0, 0.15, 0.001});
  CHECK_THROWS_WITH_AS(World{a}, doctest::Contains("wanderer radius must be in [0.02, 100]"), std::invalid_argument);
  a.wanderers.back().radius = 0.25;
  a.wanderers.back().speed = 40.0;  // within kMaxSpeed, but 4 m per 0.1 s sub-step
  WorldConfig coarse;
  coarse.substep = 0.1;
  CHECK_THROWS_WITH_AS((World{a, coarse}), doctest::Contains("moves more than 2 m in one sub-step"), std::invalid_argument);
  a.wanderers.back().speed = 0.3;
  World ok(a, coarse);
  ok.advance(1.0);
  CHECK(ok.wanderers().size() == 1);
}

TEST_CASE("the robot's size and motion are bounded (Box2D: ComputeMass area, RayCast zero-length ray)") {
  WorldConfig tiny;
  tiny.length = tiny.width = 1e-4;
  CHECK_THROWS_WITH_AS(tiny.validate(), doctest::Contains("length and width must be in [0.02, 100] metres"), std::invalid_argument);
  WorldConfig huge;
  huge.width = 1e30;
  CHECK_THROWS_AS(huge.validate(), std::invalid_argument);
  WorldConfig fast;
  fast.speed = 1e39;
  CHECK_THROWS_WITH_AS(fast.validate(), doctest::Contains("WorldConfig: speed: |v| must be at most 50 m/s"), std::invalid_argument);
  WorldConfig spin;
  spin.turn_rate_deg = 1e6;
  CHECK_THROWS_WITH_AS(spin.validate(), doctest::Contains("turn_rate_deg"), std::invalid_argument);
  WorldConfig iterations;
  iterations.velocity_iterations = 1000000;
  CHECK_THROWS_AS(iterations.validate(), std::invalid_argument);
  WorldConfig trail;
  trail.trail_capacity = std::size_t(1) << 40;
  CHECK_THROWS_WITH_AS(trail.validate(), doctest::Contains("trail_capacity"), std::invalid_argument);
  WorldConfig range;
  range.sensors.max_range = 1e39;
  CHECK_THROWS_WITH_AS(range.validate(), doctest::Contains("max_range must be in (0, 1000"), std::invalid_argument);

  World w(square());
  CHECK_THROWS_WITH_AS(w.drive(1e300, 0), doctest::Contains("World.drive: |v| must be at most 50 m/s"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(w.add_behavior(1e300, 0), doctest::Contains("World.add_behavior"), std::invalid_argument);
  CHECK_THROWS_AS(w.add_behavior(0, 1e9), std::invalid_argument);
  CHECK_THROWS_AS(w.drive(NAN, 0), std::invalid_argument);
  CHECK(w.behavior_count() == 3);  // nothing was added by the refused call
  w.drive(limits::kMaxSpeed, 0);   // the limit itself is allowed
  w.advance(0.5);
  CHECK(std::isfinite(w.pose().x));
}

TEST_CASE("a robot that leaves an open arena stops the world with an exception, not an abort") {
  Arena open;
  open.name = "open";
  open.walls = {{{0, -1}, {0, 1}}};
  open.xmin = -1, open.ymin = -2, open.xmax = 1, open.ymax = 2;
  open.start = {0.5, 0, 0};
  World w(open);
  w.place({999, 0, 0});
  w.drive(limits::kMaxSpeed, 0);
  std::string error;
  for (int k = 0; k < 100 && error.empty(); ++k) error = error_of([&] { w.advance(1.0); });
  CHECK(error.find("the robot left the world (beyond 2000 m from the origin)") != std::string::npos);
  w.reset();
  CHECK(w.pose().x == doctest::Approx(0.5));
}

TEST_CASE("outlines: degenerate, too many points, self-intersecting, conflicting keys") {
  CHECK(arena_error(R"("walls": [{"segment": [1, 1, 1, 1]}], )" + kStart).find("a segment at least 0.001 m long") != std::string::npos);
  CHECK(arena_error(R"("walls": [{"polygon": [[0, 0], [0, 0], [0, 0]]}], )" + kStart).find("at least 3 distinct points") !=
        std::string::npos);
  // A repeated closing point is one point, not a zero-length edge.
  const Arena closed = parse_arena("{" + std::string(R"("walls": [{"polygon": [[0, 0], [6, 0], [6, 6], [0, 6], [0, 0]]}], )") +
                                   kStart + "}", "user.json");
  CHECK(closed.walls.size() == 4);
  CHECK(arena_error(R"("walls": [{"polygon": [[0, 0], [6, 6], [6, 0], [0, 6]]}], )" + kStart).find("a simple polygon") !=
        std::string::npos);
  CHECK(arena_error(kBox + R"(, "obstacles": [{"polygon": [[1, 1], [2, 2], [2, 1], [1, 2]]}], )" + kStart).find("edge 0-1 meets edge 2-3") !=
        std::string::npos);
  // Concave obstacles are fine (they are edges to Box2D, never polygon shapes).
  CHECK(arena_error(kBox + R"(, "obstacles": [{"polygon": [[1, 1], [2, 1], [1.5, 1.5], [2, 2], [1, 2]]}], )" + kStart) == "");
  CHECK(arena_error(R"("walls": [{"segment": [0, 0, 1, 1], "polygon": [[0, 0], [1, 0], [1, 1]]}], )" + kStart)
            .find("only one of \"segment\", \"polygon\", \"polyline\"") != std::string::npos);
  CHECK(arena_error(kBox + R"(, "obstacles": [{"polygon": [[1, 1], [2, 1], [2, 2]], "angle_deg": 10}], )" + kStart)
            .find("obstacles[0].angle_deg") != std::string::npos);
  std::string many = R"("walls": [{"polyline": [)";
  for (int i = 0; i <= int(limits::kMaxOutlinePoints); ++i) many += (i ? ", [" : "[") + std::to_string(i * 0.01) + ", 0]";
  CHECK(arena_error(many + "]}], " + kStart).find("at most 10000 points") != std::string::npos);
}

TEST_CASE("the start, the wanderers and the bounds must agree with the geometry") {
  CHECK(arena_error(kBox + R"(, "obstacles": [{"box": [3, 3, 1, 1]}], )" + kStart).find("lies inside obstacles[0]") !=
        std::string::npos);
  CHECK(arena_error(kBox + R"(, "obstacles": [{"box": [2, 2, 1, 1]}], "wanderers": [{"position": [2, 2]}], )" + kStart)
            .find("wanderers[0].position") != std::string::npos);
  CHECK(arena_error(kBox + R"(, "bounds": [0, 0, 5, 5], )" + kStart).find("bounds that contain every wall") != std::string::npos);
  CHECK(arena_error(kBox + R"(, "bounds": [0, 0, 6, 6], )" + kStart) == "");
}

TEST_CASE("deep or huge JSON is refused before parsing, and no message dumps a whole document") {
  const std::string deep = R"({"walls": )" + std::string(100000, '[') + std::string(100000, ']') + "}";
  const std::string e = error_of([&] { parse_arena(deep, "deep.json"); });
  CHECK(e.find("deeper than 64 levels") != std::string::npos);
  CHECK(e.size() < 200);
  std::string wide = R"({"walls": [{"segment": [)";
  for (int i = 0; i < 100000; ++i) wide += "1, ";
  wide += "1]}], " + kStart + "}";
  const std::string w = error_of([&] { parse_arena(wide, "wide.json"); });
  CHECK(w.find("an array of 100001 items") != std::string::npos);
  CHECK(w.size() < 300);
}

TEST_CASE("wall count: limited, and construction goes by probes beyond one body's reach") {
  std::string walls = R"("walls": [)";
  for (int i = 0; i < 5000; ++i) walls += (i ? ", " : "") + std::string(R"({"segment": [)") + std::to_string(i * 0.1) + ", 10, " + std::to_string(i * 0.1) + ", 11]}";
  walls += R"(, {"polygon": [[-1, -1], [501, -1], [501, 12], [-1, 12]]}])";
  const Arena many = parse_arena("{" + walls + R"(, "start": {"x": 3, "y": 3, "heading_deg": 90}})", "many.json");
  CHECK(many.walls.size() == 5004);
  WorldConfig quick;
  quick.speed = 1.0;
  World w(many, quick);
  w.apply(World::kForward);
  for (int k = 0; k < 200; ++k) w.advance(0.1);  // into the wall row at y = 10
  CHECK(w.collisions() >= 1);
  CHECK(w.pose().y < 10.0);

  Arena too_many = square();
  too_many.walls.assign(limits::kMaxStaticEdges + 1, Segment{{0, 0}, {1, 1}});
  CHECK_THROWS_WITH_AS(World{too_many}, doctest::Contains("at most 100000 are allowed"), std::invalid_argument);
}

TEST_CASE("render clips to the image: a robot far outside the bounds draws nothing there and does not overflow") {
  World w(square());
  w.place({999, -999, 1.0});
  const Image img = render(w, RenderOptions{});
  CHECK(img.width > 0);
  CHECK(img.rgb.size() == std::size_t(img.width) * img.height * 3);
}
