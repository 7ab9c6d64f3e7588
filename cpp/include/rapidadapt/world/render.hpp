#pragma once
// A picture of the world as an RGB image (row-major, height x width x 3, top row first; the
// Gymnasium rgb_array convention): the arena's route regions, walls, obstacles and wanderers,
// the robot's trail, its sensor rays (red while the sensor reads near, state 0; green otherwise)
// and the robot (blue; outlined red while touching something).
#include <cstdint>
#include <vector>

#include "rapidadapt/world/world.hpp"

namespace rapidadapt {

struct RenderOptions {
  double scale = 60.0;  // pixels per metre
  int margin = 8;       // pixels around the arena's bounds
  bool rays = true;
  bool trail = true;
  bool regions = true;
  void validate() const;
};

struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  // height * width * 3
};

Image render(const World& world, const RenderOptions& options = {});

}  // namespace rapidadapt
