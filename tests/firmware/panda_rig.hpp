#pragma once
// The whole runtime for the Panda on the deterministic executive, for tests: the
// panda-manipulability scenario (shared/spec/scenarios.md: comfort pose, flange straight line to
// (0.15, 0.55, 0.20) m in 6 s), an IdealArm, the buffers, the servo, a planner, the MPC task.
// Built once (the heap is allowed here, at init); running it must not allocate.

#include "firmware/executive/deterministic_executive.hpp"
#include "firmware/executive/panda_runtime.hpp"
#include "firmware/runtime/steady_stopwatch.hpp"
#include "tests/firmware/ideal_arm.hpp"

#include <Eigen/Core>

#include <array>

namespace pkc::test {

namespace fw = pkc::firmware;

struct RigOptions {
  bool with_mpc = true;
  int mpc_units_per_frame = 4;
  std::int64_t mpc_period_ns = 100'000'000;
  fw::AscLaw servo_fallback = fw::manipulability_asc();
  fw::AscLaw planner_law = fw::manipulability_asc();
  fw::IkLevel level = fw::IkLevel::velocity;
};

inline const models::Panda& panda_model()
{
  static constexpr models::Panda model = models::panda();
  return model;
}

inline std::array<double, 7> comfort_pose() { return panda_model().q_comfort; }

inline fw::panda::Trajectory manipulability_trajectory()
{
  ChainEvaluation<7, 6> eval;
  const Eigen::Matrix<double, 7, 1> q0(panda_model().q_comfort.data());
  evaluate_chain(panda_model(), q0, PseudoInverseSettings{}, Derivatives::none, eval);
  return fw::panda::Trajectory(eval.pose, Eigen::Vector3d(0.15, 0.55, 0.20), 6.0);
}

inline fw::ServoSettings servo_settings(const RigOptions& o)
{
  fw::ServoSettings s;
  s.command.level = o.level;
  s.fallback = o.servo_fallback;
  s.expect_plans = o.with_mpc;
  return s;
}

inline fw::AscPlannerSettings planner_settings(const RigOptions& o)
{
  fw::AscPlannerSettings s;
  s.law = o.planner_law;
  return s;
}

template <typename PlannerT = fw::panda::Planner>
struct PandaRig {
  using Mpc = fw::MpcTask<7, 6, 6, fw::panda::kPlanNodes, PlannerT, fw::panda::Trajectory>;
  using Executive = fw::DeterministicExecutive<fw::panda::Servo, Mpc, fw::SteadyStopwatch>;

  template <typename... PlannerArgs>
  explicit PandaRig(const RigOptions& o = {}, PlannerArgs&&... planner_args)
      : options(o),
        trajectory(manipulability_trajectory()),
        reference{&trajectory, 0},
        arm(comfort_pose()),
        servo(panda_model(), reference, servo_settings(o), arm, plans, snapshots),
        planner(panda_model(), reference, planner_settings(o), planner_args...),
        mpc(panda_model(), reference, servo_settings(o), fw::MpcTaskSettings{o.mpc_period_ns, 10}, planner, plans,
            snapshots),
        executive(fw::default_schedule(o.mpc_period_ns, o.mpc_units_per_frame), servo, o.with_mpc ? &mpc : nullptr,
                  stopwatch, 0)
  {
    started = servo.start(0) == fw::ServoStartStatus::ok;
  }

  RigOptions options;
  fw::panda::Trajectory trajectory;
  fw::panda::Reference reference;
  IdealArm<7> arm;
  fw::panda::PlanBuffer plans;
  fw::panda::SnapshotBuffer snapshots;
  fw::panda::Servo servo;
  PlannerT planner;
  Mpc mpc;
  fw::SteadyStopwatch stopwatch;
  Executive executive;
  bool started = false;
};

}  // namespace pkc::test
