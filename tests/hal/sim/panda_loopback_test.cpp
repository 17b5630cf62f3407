// The full path in loopback: servo-side JointInterface -> CiA 402 master -> CAN frames on two
// virtual CAN FD buses with bit timing -> 7 simulated drives -> joint states, under the virtual
// clock at 1 kHz, from power-on; and each injected fault detected.

#include "hal/canopen/canopen_joint_interface.hpp"
#include "hal/canopen/cob_id.hpp"
#include "hal/canopen/emcy.hpp"
#include "hal/canopen/object_index.hpp"
#include "hal/canopen/panda_network.hpp"
#include "hal/canopen/sdo.hpp"
#include "hal/sim/loopback_drive_network.hpp"
#include "tests/support/allocation_counter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

namespace pkc::hal {
namespace {

using canopen::CanopenJointInterface;
using canopen::kPandaJoints;
using States = std::array<JointState, kPandaJoints>;
using Targets = std::array<JointTarget, kPandaJoints>;

constexpr std::int64_t kCycle = 1'000'000;
// Panda comfort pose (docs: /work/shared/spec/robots.md); the drives power on there.
constexpr std::array<double, kPandaJoints> kComfort = {0.0, -std::numbers::pi / 4, 0.0, -3 * std::numbers::pi / 4,
                                                       0.0, std::numbers::pi / 2, std::numbers::pi / 4};

using Customize = std::function<void(std::size_t, sim::SimulatedDriveConfig&)>;

// Sits between the master and its loopback port: stamps received frames on another clock (as
// SocketCAN stamps on CLOCK_REALTIME while the executive counts monotonic time) and delivers
// injected frames first.
class MasterSidePort final : public CanPort {
public:
  MasterSidePort(CanPort& port, std::int64_t clock_offset_ns) : port_(&port), clock_offset_ns_(clock_offset_ns) {}
  CanIoResult send(const CanFrame& frame) override { return port_->send(frame); }
  CanIoResult receive(CanFrame& frame) override
  {
    if (!injected_.empty()) {
      frame = injected_.front();
      injected_.erase(injected_.begin());
      return CanIoResult::ok;
    }
    const CanIoResult result = port_->receive(frame);
    frame.timestamp_ns += clock_offset_ns_;
    return result;
  }
  [[nodiscard]] CanPortStatus status() const override { return port_->status(); }
  [[nodiscard]] bool supports_fd() const override { return port_->supports_fd(); }
  void inject(const CanFrame& frame) { injected_.push_back(frame); }

private:
  CanPort* port_;
  std::int64_t clock_offset_ns_;
  std::vector<CanFrame> injected_;
};

// The servo side and the simulated arm, stepped together under the virtual clock.
struct PandaRig {
  explicit PandaRig(const Customize& customize = {}, std::int64_t port_clock_offset_ns = 0)
      : network(canopen::kPandaBuses, canopen::kPandaDrives,
                [&customize](std::size_t joint, sim::SimulatedDriveConfig& config) {
                  config.initial_position = kComfort[joint];
                  config.boot_delay_ns = 20'000'000 + static_cast<std::int64_t>(joint) * 3'000'000;
                  if (customize) {
                    customize(joint, config);
                  }
                }),
        ports{MasterSidePort(*network.master_ports()[0], port_clock_offset_ns),
              MasterSidePort(*network.master_ports()[1], port_clock_offset_ns)},
        port_pointers{&ports[0], &ports[1]},
        joints(canopen::kPandaBuses, port_pointers, canopen::kPandaDrives, canopen::kPandaTiming)
  {
  }

  // One servo tick at t: read, compute (hold, or `command`), write; then the buses run 1 ms.
  void tick(const std::function<void(std::int64_t, const States&, Targets&)>& command = {})
  {
    network.advance_to(t);
    joints.read(t, states);
    for (std::size_t i = 0; i < kPandaJoints; ++i) {
      targets[i] = JointTarget{states[i].position, 0.0};
    }
    if (command) {
      command(t, states, targets);
    }
    joints.write(t, targets);
    t += kCycle;
  }

  // Ticks until pred() holds; returns the number of ticks, or -1 after `limit`.
  int tick_until(const std::function<bool()>& pred, int limit)
  {
    for (int n = 0; n < limit; ++n) {
      if (pred()) {
        return n;
      }
      tick();
    }
    return pred() ? limit : -1;
  }

  bool bring_up()
  {
    if (joints.start(t) != canopen::BusLoadStatus::ok) {
      return false;
    }
    joints.request(JointRequest::enable);
    if (tick_until([this] { return joints.ready(); }, 400) < 0) {
      return false;
    }
    tick();  // one cycle of fresh samples in operation enabled
    return true;
  }

  sim::LoopbackDriveNetwork network;
  std::array<MasterSidePort, canopen::kPandaBuses.size()> ports;
  std::array<CanPort*, canopen::kPandaBuses.size()> port_pointers;
  CanopenJointInterface<kPandaJoints> joints;
  States states{};
  Targets targets{};
  std::int64_t t = 0;
};

class PandaLoopback : public ::testing::Test {
protected:
  explicit PandaLoopback(const Customize& customize = {}) : rig_(customize) {}
  PandaRig rig_;
};

TEST_F(PandaLoopback, BringsSevenDrivesFromPowerOnToOperationEnabled)
{
  for (std::size_t i = 0; i < kPandaJoints; ++i) {
    EXPECT_FALSE(rig_.network.drive(i).booted());
    EXPECT_EQ(rig_.joints.health(i).power, DrivePower::off);
  }
  ASSERT_EQ(rig_.joints.start(0), canopen::BusLoadStatus::ok);
  rig_.joints.request(JointRequest::enable);
  const int ticks = rig_.tick_until([this] { return rig_.joints.ready(); }, 400);
  ASSERT_GE(ticks, 0) << "not all drives reached operation enabled";
  for (std::size_t i = 0; i < kPandaJoints; ++i) {
    const sim::SimulatedDrive& drive = rig_.network.drive(i);
    EXPECT_EQ(drive.power_state(), canopen::PowerState::operation_enabled) << "joint " << i;
    EXPECT_EQ(drive.nmt_state(), canopen::NmtState::operational);
    // What the master wrote over SDO is what the drive now holds.
    EXPECT_EQ(drive.object(canopen::od::kModesOfOperation, 0), 8u);
    EXPECT_EQ(drive.object(canopen::od::kInterpolationTimePeriod, 1), 1u);
    EXPECT_EQ(drive.object(canopen::od::kInterpolationTimePeriod, 2), 0xFDu);  // 10^-3 s
    EXPECT_EQ(drive.object(canopen::od::kProducerHeartbeatTime, 0), 10u);
    EXPECT_EQ(drive.object(canopen::od::kTpdoCommunication, 1), canopen::tpdo_cob_id(0, static_cast<std::uint8_t>(i + 1)));
    EXPECT_EQ(rig_.joints.health(i).fault, JointFault::none);
  }
  rig_.tick();
  for (std::size_t i = 0; i < kPandaJoints; ++i) {
    ASSERT_TRUE(rig_.states[i].valid);
    // Holding at power-on pose: within one encoder increment (quantisation) of the true angle.
    EXPECT_NEAR(rig_.states[i].position, kComfort[i], canopen::kPandaJointScale.rad_per_count());
  }
}

TEST_F(PandaLoopback, TracksASineForFiveHundredCycles)
{
  ASSERT_TRUE(rig_.bring_up());
  const std::int64_t t0 = rig_.t;
  constexpr double kAmplitude = 0.2;  // rad
  constexpr double kFrequency = 1.0;  // Hz: peak velocity 1.26 rad/s, peak acceleration 7.9 rad/s^2
  const auto reference = [&](std::int64_t t, double& q, double& qd, std::size_t i) {
    const double w = 2.0 * std::numbers::pi * kFrequency;
    const double s = static_cast<double>(t - t0) * 1e-9;
    q = kComfort[i] + kAmplitude * std::sin(w * s);
    qd = kAmplitude * w * std::cos(w * s);
  };
  double worst = 0.0;
  for (int k = 0; k < 500; ++k) {
    rig_.tick([&](std::int64_t t, const States& states, Targets& targets) {
      for (std::size_t i = 0; i < kPandaJoints; ++i) {
        reference(t, targets[i].position, targets[i].velocity, i);
        if (k >= 10) {
          ASSERT_TRUE(states[i].valid) << "cycle " << k << " joint " << i;
          // The sample read at tick t was taken at the SYNC of tick t - 1 ms and reflects the
          // target sent one tick before that, interpolated over 1 ms: compare with the
          // reference 2 ms earlier.
          double q_ref = 0.0;
          double qd_ref = 0.0;
          reference(t - 2 * kCycle, q_ref, qd_ref, i);
          worst = std::max(worst, std::abs(states[i].position - q_ref));
        }
      }
    });
  }
  // Bound: the SYNC sample lands up to ~0.6 ms after the tick (bus time) and interpolation spans
  // 1 ms, so timing offsets are < 1 ms at 1.26 rad/s (1.3 mrad); the lag with velocity
  // feed-forward leaves a/wn^2 = 7.9 / (2 pi 40)^2 = 0.13 mrad; plus one increment. 2 mrad covers both.
  RecordProperty("worst_tracking_error_rad", std::to_string(worst));
  EXPECT_LT(worst, 2e-3);
  for (std::size_t i = 0; i < kPandaJoints; ++i) {
    EXPECT_EQ(rig_.joints.health(i).missed_samples, 0u);
    EXPECT_EQ(rig_.joints.health(i).fault, JointFault::none);
  }
}

TEST_F(PandaLoopback, ServoTickDoesNotAllocate)
{
  ASSERT_TRUE(rig_.bring_up());
  rig_.network.advance_to(rig_.t);
  test::NoHeapScope scope;
  rig_.joints.read(rig_.t, rig_.states);
  rig_.joints.write(rig_.t, rig_.targets);
  EXPECT_EQ(scope.allocations(), 0u);
}

TEST_F(PandaLoopback, DroppedTpdoMakesOneSampleStale)
{
  ASSERT_TRUE(rig_.bring_up());
  // Joint 3 (node 3): drop its next TPDO, the answer to the SYNC the last tick sent.
  rig_.network.bus(0).inject(sim::FrameFault{canopen::tpdo_cob_id(0, 3), 0, 1, sim::FrameFaultAction::drop, 0});
  rig_.tick();
  EXPECT_FALSE(rig_.states[2].valid);
  EXPECT_TRUE(rig_.states[1].valid);
  rig_.tick();
  EXPECT_TRUE(rig_.states[2].valid);
  EXPECT_EQ(rig_.joints.health(2).missed_samples, 1u);
  EXPECT_EQ(rig_.joints.health(2).fault, JointFault::none);
}

TEST_F(PandaLoopback, DelayedTpdoIsCountedMissedThenLate)
{
  ASSERT_TRUE(rig_.bring_up());
  rig_.network.bus(1).inject(sim::FrameFault{canopen::tpdo_cob_id(0, 6), 0, 1, sim::FrameFaultAction::delay, 1'500'000});
  for (int k = 0; k < 4; ++k) {
    rig_.tick();
  }
  EXPECT_EQ(rig_.joints.health(5).missed_samples, 1u);
  EXPECT_EQ(rig_.joints.health(5).late_samples, 1u);
  EXPECT_TRUE(rig_.states[5].valid);
  EXPECT_EQ(rig_.joints.health(5).fault, JointFault::none);
}

TEST_F(PandaLoopback, PersistentTpdoLossBecomesPdoTimeout)
{
  ASSERT_TRUE(rig_.bring_up());
  rig_.network.bus(0).inject(sim::FrameFault{canopen::tpdo_cob_id(0, 2), 0, 1000, sim::FrameFaultAction::drop, 0});
  for (int k = 0; k < 5; ++k) {
    rig_.tick();
  }
  EXPECT_EQ(rig_.joints.health(1).fault, JointFault::pdo_timeout);
  EXPECT_FALSE(rig_.joints.ready());
  EXPECT_EQ(rig_.joints.health(0).fault, JointFault::none);
}

TEST_F(PandaLoopback, BusOffFaultsOnlyTheJointsOnThatBus)
{
  ASSERT_TRUE(rig_.bring_up());
  rig_.network.bus(1).set_bus_off(0, true);  // the master's controller on bus 1
  rig_.tick();
  rig_.tick();
  for (std::size_t i = 0; i < kPandaJoints; ++i) {
    EXPECT_EQ(rig_.joints.health(i).fault, i >= 4 ? JointFault::bus_off : JointFault::none) << "joint " << i;
  }
}

TEST_F(PandaLoopback, DriveFaultReportsEmcyAndResetsToOperationEnabled)
{
  ASSERT_TRUE(rig_.bring_up());
  rig_.network.drive(4).inject_fault(canopen::emcy_code::kOverTemperatureDevice);
  rig_.tick();
  rig_.tick();
  EXPECT_EQ(rig_.joints.health(4).fault, JointFault::drive_fault);
  EXPECT_EQ(rig_.joints.health(4).power, DrivePower::fault);
  EXPECT_EQ(rig_.joints.health(4).emcy_code, canopen::emcy_code::kOverTemperatureDevice);
  EXPECT_EQ(rig_.joints.health(4).error_register,
            canopen::error_register::kGeneric | canopen::error_register::kTemperature);
  EXPECT_EQ(rig_.joints.health(3).fault, JointFault::none);

  // While the cause persists a fault reset does not take.
  rig_.joints.request(JointRequest::fault_reset);
  for (int k = 0; k < 5; ++k) {
    rig_.tick();
  }
  EXPECT_EQ(rig_.network.drive(4).power_state(), canopen::PowerState::fault);

  rig_.network.drive(4).clear_fault_cause();
  rig_.joints.request(JointRequest::fault_reset);
  ASSERT_GE(rig_.tick_until([this] { return rig_.joints.ready(); }, 20), 0);
  EXPECT_EQ(rig_.network.drive(4).power_state(), canopen::PowerState::operation_enabled);
  EXPECT_EQ(rig_.joints.health(4).emcy_code, canopen::emcy_code::kNoError);
}

// Lets heartbeats run, then silences joint 7's; returns the ticks until the master reports it
// lost (100 if never). The consumer timeout is 25 ms and the last heartbeat was up to 10 ms
// before silencing, so detection takes 15..27 ticks.
int ticks_until_joint_7_heartbeat_is_lost(PandaRig& rig)
{
  for (int k = 0; k < 30; ++k) {
    rig.tick();
  }
  rig.network.drive(6).set_heartbeat_enabled(false);
  int ticks = 0;
  while (rig.joints.health(6).fault == JointFault::none && ticks < 100) {
    rig.tick();
    ++ticks;
  }
  EXPECT_EQ(rig.joints.health(6).fault, JointFault::heartbeat_lost);
  return ticks;
}

TEST_F(PandaLoopback, HeartbeatLossIsDetectedAfterTheConsumerTimeout)
{
  ASSERT_TRUE(rig_.bring_up());
  const int ticks = ticks_until_joint_7_heartbeat_is_lost(rig_);
  EXPECT_GE(ticks, 15);
  EXPECT_LE(ticks, 27);
  EXPECT_EQ(rig_.joints.health(5).fault, JointFault::none);
}

// SocketCAN stamps frames on CLOCK_REALTIME (about 1.7e18 ns), the executive runs on monotonic
// time from the run's start: supervision must use the caller's clock, or a lost heartbeat is never
// noticed.
TEST(PandaLoopbackPortClock, HeartbeatLossIsDetectedWhenThePortStampsOnAnotherClock)
{
  PandaRig rig({}, 1'700'000'000'000'000'000);
  ASSERT_TRUE(rig.bring_up());
  for (const JointState& state : rig.states) {
    EXPECT_GT(state.stamp_ns, rig.t - 2 * kCycle);  // the caller's clock, not the port's
    EXPECT_LE(state.stamp_ns, rig.t);
  }
  const int ticks = ticks_until_joint_7_heartbeat_is_lost(rig);
  EXPECT_GE(ticks, 15);
  EXPECT_LE(ticks, 27);
}

// CAN_ERR_CRTL | CAN_ERR_BUSERROR (0x084, linux/can/error.h) is node 4's EMCY COB-ID, and 0x284 its
// TPDO2's: an error frame on the bus must neither fault joint 4 nor overwrite its sample.
TEST_F(PandaLoopback, ErrorFramesAreNotTakenForEmcyOrPdo)
{
  ASSERT_TRUE(rig_.bring_up());
  CanFrame error;
  error.error = true;
  error.id = 0x084;
  error.length = 8;
  error.data = {0x00, 0x04, 0x00, 0x00, 0x00, 0x00, 0x10, 0x20};
  rig_.ports[0].inject(error);
  error.id = 0x284;
  error.data = {0xFF, 0xFF, 0xFF, 0x7F, 0x00, 0x00, 0x00, 0x00};
  rig_.ports[0].inject(error);
  for (int k = 0; k < 5; ++k) {
    rig_.tick();
  }
  EXPECT_EQ(rig_.joints.health(3).fault, JointFault::none);
  EXPECT_EQ(rig_.joints.health(3).emcy_code, canopen::emcy_code::kNoError);
  EXPECT_LT(std::abs(rig_.states[3].velocity), 1e-3);
  EXPECT_TRUE(rig_.joints.ready());
}

TEST_F(PandaLoopback, QuickStopBringsDrivesToRestAndDisabled)
{
  ASSERT_TRUE(rig_.bring_up());
  rig_.joints.request(JointRequest::quick_stop);
  ASSERT_GE(rig_.tick_until(
                [this] {
                  for (std::size_t i = 0; i < kPandaJoints; ++i) {
                    if (rig_.network.drive(i).power_state() != canopen::PowerState::switch_on_disabled) {
                      return false;
                    }
                  }
                  return true;
                },
                50),
            0);
  rig_.tick();  // the master sees the new statuswords one cycle later
  EXPECT_FALSE(rig_.joints.ready());
  for (std::size_t i = 0; i < kPandaJoints; ++i) {
    EXPECT_EQ(rig_.joints.health(i).power, DrivePower::disabled);
    EXPECT_EQ(rig_.network.drive(i).velocity(), 0.0);
  }
}

std::vector<double> sine_run_positions()
{
  PandaRig rig;
  EXPECT_TRUE(rig.bring_up());
  std::vector<double> positions;
  for (int k = 0; k < 100; ++k) {
    rig.tick([](std::int64_t t, const States&, Targets& targets) {
      for (std::size_t i = 0; i < kPandaJoints; ++i) {
        targets[i].position = kComfort[i] + 0.1 * std::sin(static_cast<double>(t) * 3e-9);
      }
    });
    for (const JointState& state : rig.states) {
      positions.push_back(state.position);
    }
  }
  return positions;
}

TEST(PandaLoopbackDeterminism, RunsAreBitExactRepeatable)
{
  const std::vector<double> first = sine_run_positions();
  const std::vector<double> second = sine_run_positions();
  ASSERT_EQ(first.size(), second.size());
  for (std::size_t k = 0; k < first.size(); ++k) {
    ASSERT_EQ(first[k], second[k]) << "sample " << k;
  }
}

class PandaLoopbackWithoutInterpolationPeriod : public PandaLoopback {
protected:
  PandaLoopbackWithoutInterpolationPeriod()
      : PandaLoopback([](std::size_t joint, sim::SimulatedDriveConfig& config) {
          config.has_interpolation_period = joint != 2;
        })
  {
  }
};

TEST_F(PandaLoopbackWithoutInterpolationPeriod, SdoAbortIsReportedWithItsCode)
{
  ASSERT_EQ(rig_.joints.start(0), canopen::BusLoadStatus::ok);
  rig_.joints.request(JointRequest::enable);
  rig_.tick_until([this] { return rig_.joints.health(2).fault != JointFault::none; }, 200);
  EXPECT_EQ(rig_.joints.health(2).fault, JointFault::sdo_abort);
  EXPECT_EQ(rig_.joints.health(2).sdo_abort_code, canopen::sdo_abort::kObjectDoesNotExist);
  EXPECT_EQ(rig_.joints.health(2).power, DrivePower::off);
  EXPECT_EQ(rig_.joints.health(1).fault, JointFault::none);
}

}  // namespace
}  // namespace pkc::hal
