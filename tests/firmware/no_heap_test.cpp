// After init, a 10 s run of the whole runtime (servo, MPC with the ASC planner, buffers,
// executive, statistics) makes no heap allocation.

#include "tests/firmware/panda_rig.hpp"
#include "tests/support/allocation_counter.hpp"

#include <gtest/gtest.h>

#include <memory>

namespace pkc::firmware {
namespace {

TEST(FirmwareRuntime, TenSecondRunAllocatesNothingAfterInit)
{
  auto rig = std::make_unique<test::PandaRig<>>();
  ASSERT_TRUE(rig->started);
  const test::NoHeapScope scope;
  rig->executive.run_frames(10'000);
  EXPECT_EQ(scope.allocations(), 0U);
  EXPECT_EQ(rig->mpc.plans_published(), 100U);
}

}  // namespace
}  // namespace pkc::firmware
