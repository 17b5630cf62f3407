#pragma once
// Constant description of a serial chain of revolute joints (Pinocchio's "Model"): modified
// Denavit–Hartenberg table, joint limits, comfort pose and swept-sphere (capsule) link model.
// Per-call workspaces live elsewhere; this is constexpr data.

#include <array>
#include <limits>

namespace pkc {

// Craig's modified DH: T_{i-1,i} = RotX(alpha) TransX(a) RotZ(theta + q_i) TransZ(d).
struct DhParameters {
  double a = 0.0;
  double d = 0.0;
  double alpha = 0.0;
  double theta = 0.0;  // constant offset added to the joint angle
};

// A capsule around the segment between the origins of two frames.
// Frame indices: 0 = base, 1..N = joint frames (frame i moves with joints 1..i), N+1 = flange.
struct LinkCapsule {
  int from_frame = 0;
  int to_frame = 0;
  double radius = 0.0;
};

// Which rows of the spatial velocity the task controls.
enum class TaskSpace {
  planar_position,        // (x, y): M = 2
  position_orientation,   // (x, y, z, omega_x, omega_y, omega_z): M = 6
};

// A limit the robot's data sheet does not give.
template <int N>
constexpr std::array<double, N> no_limit()
{
  std::array<double, N> a{};
  a.fill(std::numeric_limits<double>::infinity());
  return a;
}

template <int N, int M, int C>
struct RobotModel {
  static constexpr int dof = N;
  static constexpr int task_dim = M;
  static constexpr int capsule_count = C;
  static constexpr int frame_count = N + 2;
  static_assert(N > M, "a redundant chain has more joints than task coordinates");
  static_assert(M == 2 || M == 6, "task spaces: planar position (2) or full pose (6)");

  std::array<DhParameters, N> joints{};
  DhParameters flange{};
  std::array<double, N> q_min{};
  std::array<double, N> q_max{};
  std::array<double, N> qd_max{};
  std::array<double, N> qdd_max{};
  std::array<double, N> qddd_max = no_limit<N>();  // jerk, rad/s^3
  std::array<double, N> q_comfort{};
  std::array<LinkCapsule, C> capsules{};

  static constexpr TaskSpace task_space =
      M == 2 ? TaskSpace::planar_position : TaskSpace::position_orientation;
};

}  // namespace pkc
