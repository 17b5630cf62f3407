// The PKC in MPC mode on acceleration level (seed Sec. IV-D; benchmark B4's controller settings,
// T_PKC = 1 s, MPC period 100 ms, executed at 1 kHz, with a control weight that lets it avoid the
// obstacle) on the planar4-obstacle scenario: every horizon starts from the executed state at its
// start, joint velocity included, its first control is the one applied there, the motion clears
// the obstacle, and the run is deterministic; the ASC guess is the Newmark rollout of the
// horizon. On velocity level a horizon ignores its initial joint velocity, so only this level can
// tell whether the prediction hands it over.

#include "control/collision/collision_world.hpp"
#include "control/collision/distance_gradient.hpp"
#include "control/collision/distance_to_obstacle.hpp"
#include "control/models/planar4.hpp"
#include "control/pkc/collision_aware_objective.hpp"
#include "control/pkc/executed_motion.hpp"
#include "control/pkc/predictive_controller.hpp"
#include "control/pkc/receding_horizon.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

namespace pkc {
namespace {

constexpr auto planar = models::planar4();
using Vec4 = Eigen::Vector4d;
using World = collision::CollisionWorld<1, 0>;
using Objective = CollisionAwareObjective<4, 2, 4, World>;
constexpr int kNodes = 11;  // T_PKC = 1 s at h_PKC = 0.1 s
using Controller =
    PredictiveController<models::Planar4, kNodes, IkLevel::acceleration, LimitRows{true, true, true}, Objective>;
using Motion = ExecutedMotion<models::Planar4, IkLevel::acceleration, Objective>;
using Plan = NullspacePlan<4, kNodes>;
constexpr double kServoPeriod = 1e-3;
constexpr int kStepsPerCycle = 100;

// shared/spec/scenarios.md, planar4-obstacle.
struct Planar4Obstacle {
  Vec4 q0{1.0, -0.6, -0.6, -0.6};
  double duration = 3.8;
  World world;
  StraightLineTrajectory<2> line;

  Planar4Obstacle()
  {
    (void)world.add(collision::Obstacle::of(collision::Sphere{Eigen::Vector3d(0.34, 0.59, 0.0), 0.08}));
    ChainEvaluation<4, 2> e;
    evaluate_chain(planar, q0, PseudoInverseSettings{}, Derivatives::none, e);
    line = StraightLineTrajectory<2>(e.pose, Eigen::Vector3d(0.70, 0.75, 0.0), duration);
  }

  // l = 20 l_CA + 0.001 l_u. On acceleration level u works against the damping k qd, so a nullspace
  // velocity v costs about k^2 |v|^2 / 2 in l_u: with weight 1 the plan hardly leaves RMRC (min
  // distance -0.120 m), with 0.001 it clears the obstacle.
  [[nodiscard]] Objective objective() const
  {
    Objective o;
    o.secondary.weights = ObjectiveWeights{0.0, 0.0, 0.001, 0.0, 0.3};
    o.collision_weight = 20.0;
    o.world = &world;
    return o;
  }

  [[nodiscard]] double min_distance(const Vec4& q) const
  {
    FrameKinematics<4> frames;
    forward_kinematics(planar, q, frames);
    double d = std::numeric_limits<double>::infinity();
    for (const LinkCapsule& link : planar.capsules) {
      d = std::min(d, collision::distance(collision::link_capsule(frames, link), world.obstacle(0)).distance);
    }
    return d;
  }
};

// B4's solver settings.
PredictiveControllerSettings settings(InitialGuess guess)
{
  PredictiveControllerSettings s;
  s.initial_guess = guess;
  s.asc_gain = 1.0;
  s.sqp.max_iterations = 100;
  s.sqp.stationarity_tolerance = 1e-6;
  s.sqp.complementarity_tolerance = 1e-6;
  s.sqp.feasibility_tolerance = 1e-8;
  return s;
}

struct HorizonStart {
  double t0 = 0.0;
  Vec4 q_initial;
  Vec4 qd_initial;
  Vec4 u_previous;
  bool solved = false;
  Plan plan{};  // the plan published by this horizon's solve (solved only)
};

struct AccelerationRun {
  RecedingHorizonStats stats;
  std::vector<HorizonStart> horizons;
  std::vector<Vec4> q;   // executed state at servo step i (time i h_RT), from i = 0
  std::vector<Vec4> qd;
  double min_distance = 0.0;
  double max_task_error = 0.0;

  // Index of the servo step at time t.
  [[nodiscard]] static std::size_t step_at(double t) { return static_cast<std::size_t>(std::llround(t / kServoPeriod)); }
};

AccelerationRun run_mpc()
{
  const Planar4Obstacle sc;
  const Objective objective = sc.objective();
  auto controller = std::make_unique<Controller>(planar, objective, PkcSettings{}, settings(InitialGuess::shifted_previous));
  Motion motion(planar, objective, PkcSettings{}, sc.q0, kServoPeriod);
  AccelerationRun run;
  run.q.push_back(motion.q());
  run.qd.push_back(motion.qd());
  run.min_distance = sc.min_distance(motion.q());
  auto solve_hook = [&](int, auto&& solve) {
    const PlannerStatus status = solve();
    const auto& hz = controller->problem().horizon();
    HorizonStart start{hz.t0, hz.q_initial, hz.qd_initial, hz.u_previous, status == PlannerStatus::done, {}};
    if (start.solved) {
      start.plan = controller->plan();
    }
    run.horizons.push_back(start);
    return status;
  };
  auto step_hook = [&](const Motion& m) {
    run.q.push_back(m.q());
    run.qd.push_back(m.qd());
    run.min_distance = std::min(run.min_distance, sc.min_distance(m.q()));
    run.max_task_error =
        std::max(run.max_task_error, task_error<2>(sc.line.at(m.time()).pose, m.evaluation().pose).norm());
  };
  run.stats = run_receding_horizon(*controller, motion, sc.line, sc.duration, kServoPeriod, kStepsPerCycle,
                                   solve_hook, step_hook);
  return run;
}

TEST(PredictiveControllerAccelerationLevel, ClearsTheObstacleThatRmrcPassesThrough)
{
  const AccelerationRun run = run_mpc();
  EXPECT_EQ(run.stats.cycles, 38);
  EXPECT_EQ(run.stats.failed_solves, 0);
  ASSERT_EQ(run.q.size(), 3801U);  // the whole motion executed
  // RMRC: -0.120 m; measured +0.051 m (scenarios.md: a motion keeping +0.05 m exists).
  EXPECT_GT(run.min_distance, 0.0);
  EXPECT_LT(run.max_task_error, 1e-3);  // the task is still tracked (measured 6e-5 m)
}

// The horizon solved during a cycle starts where the motion is when that cycle ends: its q and,
// on this level, its qd are the executed ones at t0, bit for bit (the prediction is the motion
// itself stepped with the plan in force). A horizon handed the qd of the cycle's start instead
// would start up to 0.33 rad/s off.
TEST(PredictiveControllerAccelerationLevel, EveryHorizonStartsFromTheExecutedStateAtItsStart)
{
  const AccelerationRun run = run_mpc();
  ASSERT_EQ(run.horizons.size(), 39U);  // the first before the motion, one per cycle
  double max_qd_change = 0.0;           // over one cycle, at the horizon starts
  for (std::size_t n = 0; n < run.horizons.size(); ++n) {
    const HorizonStart& hz = run.horizons[n];
    EXPECT_DOUBLE_EQ(hz.t0, 0.1 * static_cast<double>(n));
    const std::size_t i = AccelerationRun::step_at(hz.t0);
    ASSERT_LT(i, run.q.size());
    EXPECT_EQ(hz.q_initial, run.q[i]) << "horizon " << n;
    EXPECT_EQ(hz.qd_initial, run.qd[i]) << "horizon " << n;
    if (i >= kStepsPerCycle) {
      max_qd_change = std::max(max_qd_change, (run.qd[i] - run.qd[i - kStepsPerCycle]).norm());
    }
  }
  EXPECT_GT(max_qd_change, 0.1);  // the joint velocity changes within a cycle: the check can tell
}

// Continuity: node 0 of every plan is the control the previous plan applies at the new start, so
// the executed control has no jump where one plan takes over from the other.
TEST(PredictiveControllerAccelerationLevel, FirstControlOfEveryHorizonIsTheOneAppliedAtItsStart)
{
  const AccelerationRun run = run_mpc();
  ASSERT_FALSE(run.horizons.empty());
  ASSERT_TRUE(run.horizons.front().solved);
  EXPECT_EQ(run.horizons.front().plan.u[0], Vec4::Zero());  // at rest before the motion starts
  const Plan* in_force = &run.horizons.front().plan;
  double max_control = 0.0;
  for (std::size_t n = 1; n < run.horizons.size(); ++n) {
    const HorizonStart& hz = run.horizons[n];
    ASSERT_TRUE(hz.solved) << "horizon " << n;
    const std::int64_t t0_ns = std::llround(hz.t0 * 1e9);
    const Vec4 applied = interpolate(*in_force, t0_ns);
    EXPECT_EQ(hz.plan.start_ns, t0_ns);
    EXPECT_EQ(hz.u_previous, applied) << "horizon " << n;
    EXPECT_EQ(hz.plan.u[0], applied) << "horizon " << n;
    for (const Vec4& u : hz.plan.u) {
      max_control = std::max(max_control, u.norm());
    }
    in_force = &hz.plan;
  }
  EXPECT_GT(max_control, 1.0);  // the plans move the nullspace: continuity is not that of zeros
}

TEST(PredictiveControllerAccelerationLevel, IsBitForBitDeterministic)
{
  const AccelerationRun a = run_mpc();
  const AccelerationRun b = run_mpc();
  EXPECT_EQ(a.q, b.q);
  EXPECT_EQ(a.qd, b.qd);
  ASSERT_EQ(a.horizons.size(), b.horizons.size());
  for (std::size_t n = 0; n < a.horizons.size(); ++n) {
    for (int k = 0; k < kNodes; ++k) {
      EXPECT_EQ(a.horizons[n].plan.u[static_cast<std::size_t>(k)], b.horizons[n].plan.u[static_cast<std::size_t>(k)])
          << "horizon " << n << " node " << k;
    }
  }
}

// The ASC guess u_k = -k_asc dl/dq (q_k) along the horizon is taken at the states of the
// horizon's own rollout: Newmark (seed eqs. 17b, 17c) from q0 and a non-zero qd0, as the shooting
// problem simulates it. A guess that dropped qd0 or stepped q by Euler would be taken elsewhere.
TEST(PredictiveControllerAccelerationLevel, AscGuessIsTakenAtTheNewmarkRolloutFromTheInitialVelocity)
{
  const Planar4Obstacle sc;
  const Objective objective = sc.objective();
  PredictiveControllerSettings s = settings(InitialGuess::asc);
  s.asc_gain = 20.0;  // B4's 1 would do; 20 puts the guess (up to 18 here) far above round-off
  auto controller = std::make_unique<Controller>(planar, objective, PkcSettings{}, s);
  const Vec4 qd0(0.3, -0.2, 0.4, 0.1);
  const Vec4 u_applied(0.5, -0.3, 0.2, 0.4);
  controller->begin(sc.line, 0.0, sc.q0, qd0, u_applied);
  ASSERT_EQ(controller->guess_used(), InitialGuess::asc);
  const Controller::X& guess = controller->initial_guess();

  auto shooting = std::make_unique<Controller::Problem>(planar, objective, PkcSettings{});
  shooting->horizon() = controller->problem().horizon();
  double f = 0.0;
  optim::Vector<0> c;
  auto g = std::make_unique<optim::Vector<Controller::Problem::num_inequality>>();
  ASSERT_TRUE(shooting->evaluate_functions(guess, f, c, *g));
  ChainEvaluation<4, 2> e;
  double max_guess = 0.0;
  for (int k = 1; k < kNodes; ++k) {
    ASSERT_NE(evaluate_chain(planar, shooting->q(k), PseudoInverseSettings{}, Derivatives::first_order, e),
              PseudoInverseStatus::singular);
    Vec4 grad_q;
    Vec4 grad_u;
    objective(planar, e, Vec4::Zero(), 0.1 * k, &grad_q, &grad_u);
    const Vec4 expected = -s.asc_gain * grad_q;
    const Vec4 u_k = guess.segment<4>((k - 1) * 4);
    EXPECT_LT((u_k - expected).norm(), 1e-12 * std::max(1.0, expected.norm())) << "node " << k;
    max_guess = std::max(max_guess, u_k.norm());
  }
  EXPECT_GT(max_guess, 1.0);  // near the obstacle l_CA pulls (measured 18): the guess is not RMRC's zeros
}

}  // namespace
}  // namespace pkc
