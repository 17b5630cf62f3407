#pragma once
// Fixed-capacity set of obstacles (static or moving at constant velocity) and of self-collision
// capsule pairs the collision-avoidance objective sums over. Sized by template parameters, owned
// by the caller (static storage on the target), never allocates.

#include "control/collision/obstacle.hpp"
#include "control/collision/self_collision_pairs.hpp"

#include <array>
#include <cstddef>

namespace pkc::collision {

enum class WorldStatus { ok, full };

template <int MaxObstacles, int MaxSelfPairs = 16>
class CollisionWorld {
public:
  static_assert(MaxObstacles > 0 && MaxSelfPairs >= 0, "capacities");
  static constexpr int obstacle_capacity = MaxObstacles;
  static constexpr int self_pair_capacity = MaxSelfPairs;

  [[nodiscard]] WorldStatus add(const Obstacle& obstacle)
  {
    if (obstacle_count_ == MaxObstacles) {
      return WorldStatus::full;
    }
    obstacles_[static_cast<std::size_t>(obstacle_count_++)] = obstacle;
    return WorldStatus::ok;
  }

  [[nodiscard]] WorldStatus add_self_pair(const CapsulePair& pair)
  {
    if (self_pair_count_ == MaxSelfPairs) {
      return WorldStatus::full;
    }
    self_pairs_[static_cast<std::size_t>(self_pair_count_++)] = pair;
    return WorldStatus::ok;
  }

  template <std::size_t K>
  [[nodiscard]] WorldStatus add_self_pairs(const std::array<CapsulePair, K>& pairs)
  {
    for (const CapsulePair& p : pairs) {
      if (add_self_pair(p) != WorldStatus::ok) {
        return WorldStatus::full;
      }
    }
    return WorldStatus::ok;
  }

  void clear()
  {
    obstacle_count_ = 0;
    self_pair_count_ = 0;
  }

  [[nodiscard]] int obstacle_count() const { return obstacle_count_; }
  [[nodiscard]] int self_pair_count() const { return self_pair_count_; }
  [[nodiscard]] const Obstacle& obstacle(int i) const { return obstacles_[static_cast<std::size_t>(i)]; }
  [[nodiscard]] Obstacle& obstacle(int i) { return obstacles_[static_cast<std::size_t>(i)]; }
  [[nodiscard]] const CapsulePair& self_pair(int i) const { return self_pairs_[static_cast<std::size_t>(i)]; }

private:
  std::array<Obstacle, static_cast<std::size_t>(MaxObstacles)> obstacles_{};
  std::array<CapsulePair, static_cast<std::size_t>(MaxSelfPairs)> self_pairs_{};
  int obstacle_count_ = 0;
  int self_pair_count_ = 0;
};

}  // namespace pkc::collision
