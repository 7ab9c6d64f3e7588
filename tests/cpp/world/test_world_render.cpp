#include <doctest/doctest.h>

#include <stdexcept>

#include "rapidadapt/world/arena.hpp"
#include "rapidadapt/world/render.hpp"
#include "rapidadapt/world/world.hpp"

using namespace rapidadapt;

namespace {
int count(const Image& img, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  int n = 0;
  for (std::size_t i = 0; i < img.rgb.size(); i += 3) n += img.rgb[i] == r && img.rgb[i + 1] == g && img.rgb[i + 2] == b;
  return n;
}
}  // namespace

TEST_CASE("render: size from the arena's bounds, robot, obstacle, rays and trail drawn") {
  World w(find_arena("static_obstacle"));
  const Image img = render(w);
  CHECK(img.width == 8 * 60 + 16);
  CHECK(img.height == 8 * 60 + 16);
  CHECK(img.rgb.size() == std::size_t(img.width) * img.height * 3);
  // The robot's footprint is 0.47 x 0.38 m = 28 x 23 px at 60 px/m; the heading line covers a little.
  CHECK(count(img, 40, 80, 200) > 500);
  CHECK(count(img, 110, 110, 110) > 3000);  // the 1 m x 1 m obstacle (60 x 60 px)
  CHECK(count(img, 60, 170, 80) > 100);     // far rays
  w.apply(World::kForward);
  for (int k = 0; k < 100; ++k) w.advance(0.05);
  CHECK(count(render(w), 150, 170, 220) > 20);  // the trail
  RenderOptions o;
  o.trail = o.rays = false;
  CHECK(count(render(w, o), 150, 170, 220) == 0);
  o.scale = 0;
  CHECK_THROWS_AS(render(w, o), std::invalid_argument);
}

TEST_CASE("render: the image's top row is the arena's top (y up)") {
  World w(find_arena("static_obstacle"));
  w.place({4.0, 7.5, 0.0});  // near the top wall
  RenderOptions o;
  o.rays = o.trail = o.regions = false;
  const Image img = render(w, o);
  int top = img.height, bottom = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const std::uint8_t* p = &img.rgb[(std::size_t(y) * img.width + x) * 3];
      if (p[0] == 40 && p[1] == 80 && p[2] == 200) top = std::min(top, y), bottom = std::max(bottom, y);
    }
  CHECK(top < img.height / 4);
  CHECK(bottom < img.height / 4);
}
