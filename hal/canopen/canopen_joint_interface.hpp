#pragma once
// JointInterface<N> over CANopen: N CiA 402 drives in CSP on one or more buses. Owns the
// per-drive state (no heap), converts radians <-> increments with each drive's JointScale and
// runs the bus-load budget before it talks to any drive.

#include "hal/canopen/bus_load.hpp"
#include "hal/canopen/cia402_master.hpp"
#include "hal/joint_interface.hpp"

#include <array>
#include <span>

namespace pkc::hal::canopen {

template <std::size_t N>
class CanopenJointInterface final : public JointInterface<N> {
public:
  // `buses`, `ports` and this object must outlive each other's use; ports[b] carries buses[b].
  CanopenJointInterface(std::span<const BusConfig> buses, std::span<CanPort* const> ports,
                        const std::array<DriveConfig, N>& drives, const CycleTiming& timing)
      : buses_(buses), drives_(drives), timing_(timing), master_(buses, ports, channels_, timing)
  {
    for (std::size_t i = 0; i < N; ++i) {
      channels_[i].config = drives[i];
    }
  }

  // Checks the bus-load budget; if it passes, every drive starts waiting for its boot-up.
  BusLoadStatus start(std::int64_t now_ns)
  {
    report_ = check_bus_load(buses_, drives_, timing_);
    started_ = report_.status == BusLoadStatus::ok;
    if (started_) {
      master_.begin(now_ns);
    }
    return report_.status;
  }

  [[nodiscard]] const BusLoadReport& bus_load_report() const { return report_; }

  void read(std::int64_t now_ns, std::array<JointState, N>& states) override
  {
    if (started_) {
      master_.receive(now_ns);
    }
    for (std::size_t i = 0; i < N; ++i) {
      const DriveChannel& drive = master_.drive(i);
      const JointScale& scale = drives_[i].scale;
      JointState& state = states[i];
      state.position = scale.counts_to_position(drive.tpdo.position_actual);
      state.velocity = scale.counts_to_velocity(drive.tpdo.velocity_actual);
      state.stamp_ns = drive.sample_stamp_ns;
      state.valid = drive.phase == DrivePhase::running && drive.sample_valid;
    }
  }

  void write(std::int64_t now_ns, const std::array<JointTarget, N>& targets) override
  {
    if (!started_) {
      return;
    }
    for (std::size_t i = 0; i < N; ++i) {
      const JointScale& scale = drives_[i].scale;
      std::int32_t position = 0;
      std::int32_t velocity = 0;
      if (scale.position_to_counts(targets[i].position, position) &&
          scale.velocity_to_counts(targets[i].velocity, velocity)) {
        master_.set_target(i, position, velocity);
      } else {
        master_.flag_fault(i, JointFault::target_out_of_range);
      }
    }
    master_.transmit(now_ns);
  }

  void request(JointRequest request) override { master_.request(request); }

  [[nodiscard]] JointHealth health(std::size_t joint) const override
  {
    const DriveChannel& drive = master_.drive(joint);
    JointHealth health;
    health.fault = drive.fault;
    health.power = power_of(drive);
    health.emcy_code = drive.emcy_code;
    health.error_register = drive.error_register;
    health.sdo_abort_code = drive.sdo_abort_code;
    health.missed_samples = drive.missed_samples;
    health.late_samples = drive.late_samples;
    return health;
  }

  [[nodiscard]] bool ready() const override
  {
    for (std::size_t i = 0; i < N; ++i) {
      const DriveChannel& drive = master_.drive(i);
      if (drive.fault != JointFault::none || power_of(drive) != DrivePower::enabled) {
        return false;
      }
    }
    return true;
  }

  [[nodiscard]] const Cia402Master& master() const { return master_; }

private:
  static DrivePower power_of(const DriveChannel& drive)
  {
    if (drive.phase != DrivePhase::running) {
      return DrivePower::off;
    }
    switch (drive.power) {
    case PowerState::operation_enabled:
      return DrivePower::enabled;
    case PowerState::quick_stop_active:
      return DrivePower::quick_stop;
    case PowerState::fault:
    case PowerState::fault_reaction_active:
      return DrivePower::fault;
    case PowerState::switch_on_disabled:
    case PowerState::ready_to_switch_on:
    case PowerState::switched_on:
      return DrivePower::disabled;
    default:
      return DrivePower::off;
    }
  }

  std::span<const BusConfig> buses_;
  std::array<DriveConfig, N> drives_;
  CycleTiming timing_;
  std::array<DriveChannel, N> channels_{};
  Cia402Master master_;
  BusLoadReport report_{};
  bool started_ = false;
};

}  // namespace pkc::hal::canopen
