#pragma once
// Franka Emika Panda, 7 revolute joints (numbers: shared/spec/robots.md).

#include "control/robot_model.hpp"

#include <numbers>

namespace pkc::models {

using Panda = RobotModel<7, 6, 6>;

constexpr Panda panda()
{
  constexpr double pi = std::numbers::pi;
  Panda m;
  m.joints = {{
      {0.0, 0.333, 0.0},
      {0.0, 0.0, -pi / 2},
      {0.0, 0.316, pi / 2},
      {0.0825, 0.0, pi / 2},
      {-0.0825, 0.384, -pi / 2},
      {0.0, 0.0, pi / 2},
      {0.088, 0.0, pi / 2},
  }};
  m.flange = {0.0, 0.107, 0.0};
  m.q_min = {-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973};
  m.q_max = {2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973};
  m.qd_max = {2.1750, 2.1750, 2.1750, 2.1750, 2.6100, 2.6100, 2.6100};
  m.qdd_max = {15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0};
  m.qddd_max = {7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0};
  m.q_comfort = {0.0, -pi / 4, 0.0, -3 * pi / 4, 0.0, pi / 2, pi / 4};
  m.capsules = {{
      {0, 1, 0.09},  // base
      {2, 3, 0.08},  // upper arm
      {3, 4, 0.07},  // elbow
      {4, 5, 0.07},  // forearm
      {5, 7, 0.06},  // wrist
      {7, 8, 0.06},  // hand
  }};
  return m;
}

}  // namespace pkc::models
