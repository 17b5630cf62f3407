#pragma once
// An in-memory arm behind the HAL's JointInterface: each joint follows its target exactly, one
// tick late (the reading at tick k is the target written at tick k-1), with fault injection:
// an offset or NaN added to a joint's reading, a joint fault, losing readiness.

#include "hal/joint_interface.hpp"

#include <array>
#include <cstddef>
#include <cstdint>

namespace pkc::test {

template <std::size_t N>
class IdealArm final : public hal::JointInterface<N> {
public:
  explicit IdealArm(const std::array<double, N>& q0)
  {
    for (std::size_t i = 0; i < N; ++i) {
      targets_[i] = hal::JointTarget{q0[i], 0.0};
    }
  }

  void read(std::int64_t now_ns, std::array<hal::JointState, N>& states) override
  {
    for (std::size_t i = 0; i < N; ++i) {
      states[i] = hal::JointState{targets_[i].position + reading_offset_[i],
                                  targets_[i].velocity + velocity_reading_offset_[i], now_ns, true};
    }
  }
  void write(std::int64_t, const std::array<hal::JointTarget, N>& targets) override
  {
    targets_ = targets;
    ++writes_;
  }
  void request(hal::JointRequest) override {}
  [[nodiscard]] hal::JointHealth health(std::size_t joint) const override
  {
    hal::JointHealth h;
    h.power = hal::DrivePower::enabled;
    h.fault = joint == faulted_joint_ ? hal::JointFault::drive_fault : hal::JointFault::none;
    return h;
  }
  [[nodiscard]] bool ready() const override { return ready_ && faulted_joint_ >= N; }

  void set_reading_offset(std::size_t joint, double offset) { reading_offset_[joint] = offset; }
  void set_velocity_reading_offset(std::size_t joint, double offset) { velocity_reading_offset_[joint] = offset; }
  void set_fault(std::size_t joint) { faulted_joint_ = joint; }
  [[nodiscard]] const std::array<hal::JointTarget, N>& last_targets() const { return targets_; }
  [[nodiscard]] std::uint64_t writes() const { return writes_; }

private:
  std::array<hal::JointTarget, N> targets_{};
  std::array<double, N> reading_offset_{};
  std::array<double, N> velocity_reading_offset_{};
  std::size_t faulted_joint_ = N;
  bool ready_ = true;
  std::uint64_t writes_ = 0;
};

}  // namespace pkc::test
