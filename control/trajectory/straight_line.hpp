#pragma once
// Straight-line task motion with quintic time scaling s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5,
// orientation held (shared/spec/benchmarks.md, "Common definitions").

#include "control/trajectory/task_reference.hpp"

#include <Eigen/Core>

namespace pkc {

template <int M>
class StraightLineTrajectory {
public:
  StraightLineTrajectory() = default;
  StraightLineTrajectory(const TaskPose& start, const Eigen::Vector3d& goal, double duration)
      : start_(start), goal_(goal), duration_(duration)
  {
  }

  [[nodiscard]] double duration() const { return duration_; }
  [[nodiscard]] const TaskPose& start() const { return start_; }
  [[nodiscard]] const Eigen::Vector3d& goal() const { return goal_; }

  // Clamped to the start before t = 0 and to the goal after t = duration.
  [[nodiscard]] TaskReference<M> at(double t) const
  {
    const double tau = t <= 0.0 ? 0.0 : (t >= duration_ ? 1.0 : t / duration_);
    const double tau2 = tau * tau;
    const double s = tau2 * tau * (10.0 - 15.0 * tau + 6.0 * tau2);
    const double s_dot = 30.0 * tau2 * (1.0 - 2.0 * tau + tau2) / duration_;
    const double s_ddot = 60.0 * tau * (1.0 - 3.0 * tau + 2.0 * tau2) / (duration_ * duration_);
    const Eigen::Vector3d delta = goal_ - start_.position;
    TaskReference<M> ref;
    ref.pose.orientation = start_.orientation;
    ref.pose.position = start_.position + s * delta;
    ref.velocity.setZero();
    ref.acceleration.setZero();
    if constexpr (M == 6) {
      ref.velocity.template head<3>() = s_dot * delta;
      ref.acceleration.template head<3>() = s_ddot * delta;
    } else {
      ref.velocity = s_dot * delta.template head<2>();
      ref.acceleration = s_ddot * delta.template head<2>();
    }
    return ref;
  }

private:
  TaskPose start_;
  Eigen::Vector3d goal_ = Eigen::Vector3d::Zero();
  double duration_ = 1.0;
};

}  // namespace pkc
