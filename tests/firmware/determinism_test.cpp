// Bit-exact reproducibility on the virtual clock: identical runs give identical joint-target
// streams, and how the MPC's work is sliced over minor frames changes no plan.

#include "tests/firmware/bit_identical.hpp"
#include "tests/firmware/panda_rig.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <vector>

namespace pkc::firmware {
namespace {

struct RunRecord {
  std::vector<double> targets;           // position, velocity per joint per tick
  std::vector<panda::Plan> plans;        // every published plan, in order
};

RunRecord run(const test::RigOptions& options, int frames)
{
  auto rig = std::make_unique<test::PandaRig<>>(options);
  EXPECT_TRUE(rig->started);
  RunRecord r;
  r.targets.reserve(static_cast<std::size_t>(frames) * 14);
  std::uint32_t seen = 0;
  for (int f = 0; f < frames; ++f) {
    rig->executive.run_frames(1);
    for (const hal::JointTarget& t : rig->arm.last_targets()) {
      r.targets.push_back(t.position);
      r.targets.push_back(t.velocity);
    }
    if (rig->mpc.plans_published() != seen) {
      seen = rig->mpc.plans_published();
      r.plans.push_back(rig->mpc.last_published());
    }
  }
  return r;
}

using pkc::test::bit_identical;

TEST(Determinism, TwoRunsWithTheSameInputsGiveBitIdenticalJointTargetStreams)
{
  const RunRecord a = run(test::RigOptions{}, 6'000);
  const RunRecord b = run(test::RigOptions{}, 6'000);
  ASSERT_EQ(a.targets.size(), 6'000U * 14U);
  EXPECT_TRUE(bit_identical(a.targets, b.targets));
  ASSERT_EQ(a.plans.size(), 60U);
  ASSERT_EQ(b.plans.size(), 60U);
}

TEST(Determinism, SingleSliceAndMultiSliceMpcSchedulingPublishTheSamePlans)
{
  test::RigOptions single;
  single.mpc_units_per_frame = 1'000;  // whole job in the release frame's slack
  test::RigOptions multi;
  multi.mpc_units_per_frame = 1;       // one unit per minor frame: the job spans ~26 frames
  test::RigOptions uneven;
  uneven.mpc_units_per_frame = 3;
  const RunRecord a = run(single, 3'000);
  const RunRecord b = run(multi, 3'000);
  const RunRecord c = run(uneven, 3'000);
  ASSERT_EQ(a.plans.size(), 30U);
  EXPECT_TRUE(test::runs_bit_identical(a, b));
  EXPECT_TRUE(test::runs_bit_identical(a, c));
}

// The prediction steps the command exactly as the servo will, so the predicted initial state
// of every horizon is the servo's command at the plan's start, to the last bit.
TEST(MpcTask, PredictedInitialStateIsTheServoCommandAtThePlanStart)
{
  auto rig = std::make_unique<test::PandaRig<>>();
  ASSERT_TRUE(rig->started);
  int compared = 0;
  for (int f = 0; f < 3'000; ++f) {
    const std::int64_t t = rig->executive.now_ns();
    rig->executive.run_frames(1);
    // After the tick at t the command holds for t + 1 ms; a plan for that instant was predicted
    // during the previous major frame.
    const MpcSnapshot<7>& predicted = rig->mpc.last_prediction();
    if (predicted.t_ns == t + 1'000'000 && t > 0) {
      EXPECT_EQ(std::memcmp(predicted.state.q.data(), rig->servo.command().q.data(), sizeof(double) * 7), 0)
          << "at " << predicted.t_ns;
      EXPECT_EQ(std::memcmp(predicted.state.qd.data(), rig->servo.command().qd.data(), sizeof(double) * 7), 0);
      ++compared;
    }
  }
  EXPECT_EQ(compared, 30);
}

// A servo stopped and restarted within one major frame has dropped its plans: the next job
// predicts it on the ASC fallback, as it runs, not on the plan it dropped.
TEST(MpcTask, AfterARestartWithinAMajorFrameThePredictionIsTheServoCommand)
{
  auto rig = std::make_unique<test::PandaRig<>>();
  ASSERT_TRUE(rig->started);
  rig->executive.run_frames(150);
  rig->servo.request_stop(StopReason::overrun);
  while (rig->servo.mode() != ServoMode::stopped && rig->executive.now_ns() < 199'000'000) {
    rig->executive.run_frames(1);
  }
  ASSERT_EQ(rig->servo.mode(), ServoMode::stopped);
  ASSERT_EQ(rig->servo.start(rig->executive.now_ns()), ServoStartStatus::ok);
  while (rig->executive.now_ns() < 299'000'000) {
    rig->executive.run_frames(1);
  }
  rig->executive.run_frames(1);  // the tick at 299 ms commands the state for 300 ms
  const MpcSnapshot<7>& predicted = rig->mpc.last_prediction();
  ASSERT_EQ(predicted.t_ns, 300'000'000);
  EXPECT_EQ(std::memcmp(predicted.state.q.data(), rig->servo.command().q.data(), sizeof(double) * 7), 0);
  EXPECT_EQ(std::memcmp(predicted.state.qd.data(), rig->servo.command().qd.data(), sizeof(double) * 7), 0);
}

}  // namespace
}  // namespace pkc::firmware
