#pragma once
// Planar arm with 4 revolute joints in the x–y plane, the seed's benchmark robot
// (numbers: shared/spec/robots.md). Expressed as a modified-DH chain with parallel z axes, so the
// same kinematics code serves both models.

#include "control/robot_model.hpp"

namespace pkc::models {

using Planar4 = RobotModel<4, 2, 4>;

constexpr Planar4 planar4()
{
  constexpr double l1 = 0.40;
  constexpr double l2 = 0.35;
  constexpr double l3 = 0.30;
  constexpr double l4 = 0.25;
  Planar4 m;
  m.joints = {{{0.0, 0.0, 0.0}, {l1, 0.0, 0.0}, {l2, 0.0, 0.0}, {l3, 0.0, 0.0}}};
  m.flange = {l4, 0.0, 0.0};
  m.q_min = {-2.967, -2.967, -2.967, -2.967};
  m.q_max = {2.967, 2.967, 2.967, 2.967};
  m.qd_max = {2.0, 2.0, 2.0, 2.0};
  m.qdd_max = {10.0, 10.0, 10.0, 10.0};
  m.q_comfort = {0.0, 0.5, 0.5, 0.5};
  m.capsules = {{{1, 2, 0.04}, {2, 3, 0.04}, {3, 4, 0.04}, {4, 5, 0.04}}};
  return m;
}

}  // namespace pkc::models
