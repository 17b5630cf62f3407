// The control hot paths allocate nothing: counted by the replaced operator new / malloc hook and,
// independently, by Eigen's EIGEN_RUNTIME_NO_MALLOC assertion (eigen_assert is active in tests).

#include "control/ik/differential_ik.hpp"
#include "control/models/panda.hpp"
#include "control/objectives/stage_cost.hpp"
#include "control/trajectory/straight_line.hpp"
#include "tests/support/allocation_counter.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

namespace pkc {
namespace {

// The counter itself must see allocations, or the test below could not fail.
TEST(AllocationCounter, SeesOperatorNewAndMalloc)
{
  const test::NoHeapScope scope;
  int* volatile p = new int(1);  // volatile: the pair may not be elided
  delete p;
  const std::size_t after_new = scope.allocations();
  EXPECT_GE(after_new, 1U);
  if (test::malloc_is_hooked()) {
    void* volatile m = std::malloc(16);
    std::free(m);
    EXPECT_EQ(scope.allocations(), after_new + 1U);
  }
}

TEST(ControlHotPath, AllocatesNothing)
{
  constexpr auto panda = models::panda();
  using Vec7 = Eigen::Matrix<double, 7, 1>;
  ChainEvaluation<7, 6> e;
  Eigen::Matrix<double, 7, 7> df_dq;
  Eigen::Matrix<double, 7, 7> df_dqd;
  Eigen::Matrix<double, 7, 7> df_du;
  Vec7 gq;
  Vec7 gu;
  Vec7 q(panda.q_comfort.data());
  const Vec7 u = Vec7::Constant(0.1);
  const IkGains gains;
  const ObjectiveWeights weights{4.0, 2.0, 1.0, -1.0, 0.3};
  const PseudoInverseSettings damping{0.02, 1e-3};
  evaluate_chain(panda, q, damping, Derivatives::first_order, e);
  const StraightLineTrajectory<6> line(e.pose, Eigen::Vector3d(0.15, 0.55, 0.20), 6.0);
  double sink = 0.0;
  const test::NoHeapScope scope;
  for (int k = 0; k < 100; ++k) {
    const auto ref = line.at(0.01 * k);
    evaluate_chain(panda, q, damping, Derivatives::first_order, e);
    const Vec7 qd = velocity_ik(e, ref, u, gains);
    velocity_ik_derivatives(e, ref, u, gains, df_dq, df_du);
    const Vec7 qdd = acceleration_ik(e, qd, ref, u, gains);
    acceleration_ik_derivatives(panda, e, qd, ref, u, gains, df_dq, df_dqd, df_du);
    sink += stage_cost(panda, e, u, weights, &gq, &gu) + qdd.sum();
    q += 1e-3 * qd;
  }
  EXPECT_EQ(scope.allocations(), 0U);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace pkc
