#pragma once
// Pairs of link capsules (indices into RobotModel::capsules) checked against each other.

#include <array>

namespace pkc::collision {

struct CapsulePair {
  int first = 0;
  int second = 0;
};

// Panda (control/models/panda.hpp): capsules 0 base, 1 upper arm, 2 elbow, 3 forearm, 4 wrist,
// 5 hand. Left out: adjacent capsules (they share a frame origin; base and upper arm meet at
// O_1 = O_2), and capsules one link apart, which overlap by construction at every pose (upper
// arm and forearm both reach into the 0.0825 m elbow, forearm and hand into the 0.088 m wrist).
// Of the rest, base-elbow, elbow-wrist and elbow-hand never come closer than 0.13 m within the
// joint limits (minimum over 2e5 uniformly sampled configurations), so they are left out too.
// The five pairs below are 0.15-0.28 m apart at the comfort pose and can collide.
inline constexpr std::array<CapsulePair, 5> panda_self_collision_pairs{{
    {0, 3},  // base - forearm
    {0, 4},  // base - wrist
    {0, 5},  // base - hand
    {1, 4},  // upper arm - wrist
    {1, 5},  // upper arm - hand
}};

}  // namespace pkc::collision
