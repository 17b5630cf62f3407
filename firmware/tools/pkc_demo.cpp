// Loopback-simulation demo for the Panda: the panda-manipulability scenario
// (shared/spec/scenarios.md) for 6 s on the deterministic executive, with the servo talking
// CiA 402 over two simulated CAN FD buses to seven simulated drives (hal/sim), once each with
// RMRC, servo-side ASC (k = 50) and the MPC running the ASC planner. Prints one row per run:
// manipulability, task tracking error (from the measured joint positions), fallbacks, deadline
// misses and the servo/MPC execution-time statistics of this machine.

#include "control/kinematics/forward_kinematics.hpp"
#include "firmware/executive/deterministic_executive.hpp"
#include "firmware/executive/panda_runtime.hpp"
#include "firmware/runtime/steady_stopwatch.hpp"
#include "hal/canopen/canopen_joint_interface.hpp"
#include "hal/canopen/panda_network.hpp"
#include "hal/sim/loopback_drive_network.hpp"

#include <algorithm>
#include <cstdio>
#include <memory>

namespace {

using namespace pkc;
using namespace pkc::firmware;

constexpr models::Panda kPanda = models::panda();
constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kRunFrames = 6'000;

// The HAL's CANopen joint interface with the simulated network advanced to each read.
class LoopbackJoints final : public hal::JointInterface<7> {
public:
  LoopbackJoints()
      : network_(hal::canopen::kPandaBuses, hal::canopen::kPandaDrives,
                 [](std::size_t joint, hal::sim::SimulatedDriveConfig& config) {
                   config.initial_position = kPanda.q_comfort[joint];
                   config.position_min = kPanda.q_min[joint] - 0.05;
                   config.position_max = kPanda.q_max[joint] + 0.05;
                   config.velocity_limit = kPanda.qd_max[joint] * 1.1;
                 }),
        joints_(hal::canopen::kPandaBuses, network_.master_ports(), hal::canopen::kPandaDrives,
                hal::canopen::kPandaTiming)
  {
  }

  // Power-on to operation enabled, holding the measured pose; returns the time it is ready, or -1.
  std::int64_t bring_up()
  {
    if (joints_.start(0) != hal::canopen::BusLoadStatus::ok) {
      return -1;
    }
    joints_.request(hal::JointRequest::enable);
    std::array<hal::JointState, 7> states{};
    std::array<hal::JointTarget, 7> hold{};
    for (std::int64_t t = 0; t < 2'000 * kMs; t += kMs) {
      read(t, states);
      for (std::size_t i = 0; i < 7; ++i) {
        hold[i] = hal::JointTarget{states[i].valid ? states[i].position : kPanda.q_comfort[i], 0.0};
      }
      write(t, hold);
      if (joints_.ready() && std::all_of(states.begin(), states.end(), [](const hal::JointState& s) { return s.valid; })) {
        return t + kMs;
      }
    }
    return -1;
  }

  void read(std::int64_t now_ns, std::array<hal::JointState, 7>& states) override
  {
    network_.advance_to(now_ns);
    joints_.read(now_ns, states);
    last_states_ = states;
  }
  void write(std::int64_t now_ns, const std::array<hal::JointTarget, 7>& targets) override { joints_.write(now_ns, targets); }
  void request(hal::JointRequest request) override { joints_.request(request); }
  [[nodiscard]] hal::JointHealth health(std::size_t joint) const override { return joints_.health(joint); }
  [[nodiscard]] bool ready() const override { return joints_.ready(); }
  [[nodiscard]] const std::array<hal::JointState, 7>& last_states() const { return last_states_; }

private:
  hal::sim::LoopbackDriveNetwork network_;
  hal::canopen::CanopenJointInterface<7> joints_;
  std::array<hal::JointState, 7> last_states_{};
};

enum class Method { rmrc, asc, asc_planner };

struct Row {
  const char* name = "";
  double m0 = 0.0;
  double m_min = 1e9;
  double t_m_min = 0.0;
  double max_tracking_error = 0.0;  // |w_d - w(q_measured)| position, after the drives caught up
  std::uint32_t previous_plan_fallbacks = 0;
  std::uint32_t asc_fallbacks = 0;
  std::uint32_t deadline_misses = 0;
  std::uint32_t plans = 0;
  bool stopped = false;
  ExecutiveStats stats;
};

// Static storage, as on the target: the tasks are built once per run, outside the loop.
struct Runtime {
  panda::PlanBuffer plans;
  panda::SnapshotBuffer snapshots;
};

Row run(Method method)
{
  Row row;
  row.name = method == Method::rmrc ? "RMRC" : (method == Method::asc ? "ASC k=50 (servo)" : "ASC planner (MPC)");
  auto joints = std::make_unique<LoopbackJoints>();
  const std::int64_t t0 = joints->bring_up();
  if (t0 < 0) {
    std::fprintf(stderr, "%s: drives did not come up\n", row.name);
    row.stopped = true;
    return row;
  }
  ChainEvaluation<7, 6> eval;
  const Eigen::Matrix<double, 7, 1> q_cmf(kPanda.q_comfort.data());
  evaluate_chain(kPanda, q_cmf, PseudoInverseSettings{}, Derivatives::none, eval);
  const panda::Trajectory trajectory(eval.pose, Eigen::Vector3d(0.15, 0.55, 0.20), 6.0);
  const panda::Reference reference{&trajectory, t0};

  ServoSettings servo_settings;
  servo_settings.expect_plans = method == Method::asc_planner;
  servo_settings.fallback = method == Method::rmrc ? AscLaw{} : manipulability_asc(50.0);
  AscPlannerSettings planner_settings;
  planner_settings.law = manipulability_asc(50.0);

  auto runtime = std::make_unique<Runtime>();
  auto servo = std::make_unique<panda::Servo>(kPanda, reference, servo_settings, *joints, runtime->plans, runtime->snapshots);
  auto planner = std::make_unique<panda::Planner>(kPanda, reference, planner_settings);
  auto mpc = std::make_unique<panda::Mpc>(kPanda, reference, servo_settings, MpcTaskSettings{}, *planner, runtime->plans,
                                          runtime->snapshots);
  const SteadyStopwatch watch;
  DeterministicExecutive<panda::Servo, panda::Mpc, SteadyStopwatch> executive(
      default_schedule(), *servo, method == Method::asc_planner ? mpc.get() : nullptr, watch, t0);
  if (servo->start(t0) != ServoStartStatus::ok) {
    std::fprintf(stderr, "%s: servo did not start\n", row.name);
    row.stopped = true;
    return row;
  }
  for (std::int64_t k = 0; k < kRunFrames; ++k) {
    const std::int64_t t = executive.now_ns();
    executive.run_frames(1);
    const double m = servo->manipulability();
    if (k == 0) {
      row.m0 = m;
    }
    if (m < row.m_min) {
      row.m_min = m;
      row.t_m_min = static_cast<double>(t - t0) * 1e-9;
    }
    Eigen::Matrix<double, 7, 1> q_measured;
    for (int i = 0; i < 7; ++i) {
      q_measured(i) = joints->last_states()[static_cast<std::size_t>(i)].position;
    }
    FrameKinematics<7> frames;
    forward_kinematics(kPanda, q_measured, frames);
    // The sample read at t was taken at the previous SYNC and lags the command by ~2 ms.
    const double error = (reference.at(t - 2 * kMs).pose.position - flange_pose(frames).position).norm();
    row.max_tracking_error = std::max(row.max_tracking_error, k >= 2 ? error : 0.0);
  }
  row.previous_plan_fallbacks = mpc->previous_plan_fallbacks();
  row.asc_fallbacks = servo->asc_fallbacks();
  row.deadline_misses = mpc->deadline_misses();
  row.plans = mpc->plans_published();
  row.stopped = servo->stop_reason() != StopReason::none;
  row.stats = executive.stats();
  return row;
}

double us(std::int64_t ns) { return static_cast<double>(ns) * 1e-3; }

}  // namespace

int main()
{
  std::printf("pkc-demo: panda-manipulability, 6 s, 1 kHz servo over CiA 402 loopback (2 CAN FD buses, 7 drives),\n"
              "MPC period 100 ms, 16-node plans (T_PKC = 1.5 s), deterministic executive (virtual clock)\n\n");
  const Row rows[] = {run(Method::rmrc), run(Method::asc), run(Method::asc_planner)};
  std::printf("%-18s %8s %8s %7s %6s %10s %6s %6s %6s %5s | %-24s | %-24s\n", "method", "m0", "m_min", "% m0", "t[s]",
              "track[mm]", "plans", "fb_pl", "fb_asc", "miss", "servo us med/p99/max", "MPC cycle us med/p99/max");
  for (const Row& r : rows) {
    std::printf("%-18s %8.4f %8.4f %6.1f%% %6.2f %10.3f %6u %6u %6u %5u | %7.1f %7.1f %8.1f | %7.0f %7.0f %8.0f%s\n",
                r.name, r.m0, r.m_min, 100.0 * r.m_min / r.m0, r.t_m_min, 1e3 * r.max_tracking_error, r.plans,
                r.previous_plan_fallbacks, r.asc_fallbacks, r.deadline_misses, us(r.stats.servo.median_ns()),
                us(r.stats.servo.p99_ns()), us(r.stats.servo.max_ns()), us(r.stats.mpc_cycle.median_ns()),
                us(r.stats.mpc_cycle.p99_ns()), us(r.stats.mpc_cycle.max_ns()), r.stopped ? "  STOPPED" : "");
  }
  std::printf("\nspec reference (RMRC, ideal joints): m0 = 0.0802, minimum 22.8 %% at t = 3.97 s; ASC k = 50: 40.9 %%.\n"
              "servo time includes the CAN loopback simulation of the read; medians/p99 from a log-linear\n"
              "histogram (within 6.25 %%). fb_pl: frames run on the previous plan; fb_asc: switches to ASC.\n");
  for (const Row& r : rows) {
    if (r.stopped) {
      return 1;
    }
  }
  return 0;
}
