#pragma once
// Signed distance from a capsule (a robot link) to an obstacle of any shape.

#include "control/collision/distance.hpp"
#include "control/collision/obstacle.hpp"

namespace pkc::collision {

inline SignedDistance distance(const Capsule& link, const Obstacle& obstacle)
{
  switch (obstacle.shape) {
  case ObstacleShape::capsule:
    return distance(link, obstacle.capsule);
  case ObstacleShape::rounded_box:
    return distance(link, obstacle.box);
  case ObstacleShape::sphere:
    break;
  }
  return distance(link, obstacle.sphere);
}

}  // namespace pkc::collision
