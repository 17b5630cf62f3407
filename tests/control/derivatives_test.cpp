// Every analytic derivative of the foundation against central differences (step 1e-6) at random
// configurations away from singularities. Tolerance 1e-6 relative (the bound; the seed
// reports 8e-8 / 6e-7). Relative errors are normalised by max(|reference|_inf, 1e-3): below that
// a derivative is numerically zero and round-off of the difference quotient (~1e-10) dominates.

#include "control/ik/differential_ik.hpp"
#include "control/models/panda.hpp"
#include "control/models/planar4.hpp"
#include "control/objectives/stage_cost.hpp"
#include "tests/control/derivative_report.hpp"
#include "tests/control/random_configuration.hpp"
#include "tests/support/gradient_check.hpp"

#include <gtest/gtest.h>

#include <string>

namespace pkc {
namespace {

constexpr double kTolerance = 1e-6;
constexpr double kFloor = 1e-3;
constexpr int kSamples = 40;

struct PandaCase {
  static constexpr auto model() { return models::panda(); }
  static constexpr const char* name = "panda";
  // "Away from singularities": an eighth of the comfort pose's m = 0.080 (condition number of J
  // below ~100; closer in, the difference quotient itself loses digits as kappa^2).
  static constexpr double min_manipulability = 0.01;
};
struct Planar4Case {
  static constexpr auto model() { return models::planar4(); }
  static constexpr const char* name = "planar4";
  static constexpr double min_manipulability = 0.01;
};

template <typename Case>
class Derivatives : public ::testing::Test {
protected:
  static constexpr auto model = Case::model();
  static constexpr int Dof = decltype(model)::dof;
  static constexpr int TaskDim = decltype(model)::task_dim;
  using JointVector = Eigen::Matrix<double, Dof, 1>;
  using TaskVector = Eigen::Matrix<double, TaskDim, 1>;

  SplitMix64 rng{42};

  void check(const std::string& what, double error)
  {
    test::DerivativeReport::instance().record(std::string(Case::name) + " " + what, error);
    EXPECT_LT(error, kTolerance) << what;
  }

  ChainEvaluation<Dof, TaskDim> eval_at(const JointVector& q, const PseudoInverseSettings& s = {})
  {
    ChainEvaluation<Dof, TaskDim> e;
    evaluate_chain(model, q, s, pkc::Derivatives::first_order, e);
    return e;
  }

  // A reference in the neighbourhood of the current pose, with non-zero velocity and acceleration.
  TaskReference<TaskDim> nearby_reference(const JointVector& q)
  {
    const auto e = eval_at(q + test::random_vector<Dof>(rng, 0.05));
    TaskReference<TaskDim> ref;
    ref.pose = e.pose;
    ref.velocity = test::random_vector<TaskDim>(rng, 0.3);
    ref.acceleration = test::random_vector<TaskDim>(rng, 1.0);
    return ref;
  }
};

using Cases = ::testing::Types<PandaCase, Planar4Case>;
TYPED_TEST_SUITE(Derivatives, Cases);

TYPED_TEST(Derivatives, JacobianMatchesFiniteDifferencesOfForwardKinematics)
{
  using T = TestFixture;
  constexpr int N = T::Dof;
  constexpr int M = T::TaskDim;
  for (int s = 0; s < kSamples; ++s) {
    const auto q = test::random_configuration(T::model, this->rng, TypeParam::min_manipulability);
    const auto e = this->eval_at(q);
    const auto numeric = test::central_difference_jacobian<M, N>(
        [&](const typename T::JointVector& x, typename T::TaskVector& out) {
          FrameKinematics<N> f;
          forward_kinematics(T::model, x, f);
          // Angular rows: linearise the rotation about the evaluation point.
          const Eigen::Matrix3d dR = f.rotation[N + 1] * e.frames.rotation[N + 1].transpose();
          if constexpr (M == 6) {
            out.template head<3>() = f.origin[N + 1];
            out.template tail<3>() = 0.5 * Eigen::Vector3d(dR(2, 1) - dR(1, 2), dR(0, 2) - dR(2, 0), dR(1, 0) - dR(0, 1));
          } else {
            out = f.origin[N + 1].template head<2>();
          }
        },
        q);
    this->check("J", test::relative_error(e.J, numeric, kFloor));
  }
}

TYPED_TEST(Derivatives, JacobianPartialsMatchFiniteDifferences)
{
  using T = TestFixture;
  constexpr int N = T::Dof;
  for (int s = 0; s < kSamples; ++s) {
    const auto q = test::random_configuration(T::model, this->rng, TypeParam::min_manipulability);
    const auto e = this->eval_at(q);
    double worst = 0.0;
    for (int k = 0; k < N; ++k) {
      typename T::JointVector qp = q;
      typename T::JointVector qm = q;
      qp(k) += test::kGradientCheckStep;
      qm(k) -= test::kGradientCheckStep;
      const auto numeric = ((this->eval_at(qp).J - this->eval_at(qm).J) / (2 * test::kGradientCheckStep)).eval();
      worst = std::max(worst, test::relative_error(e.dJ[k], numeric, kFloor));
    }
    this->check("dJ/dq", worst);
  }
}

TYPED_TEST(Derivatives, JacobianTimeDerivativeAndBiasDerivativeMatchFiniteDifferences)
{
  using T = TestFixture;
  constexpr int N = T::Dof;
  constexpr int M = T::TaskDim;
  for (int s = 0; s < kSamples; ++s) {
    const auto q = test::random_configuration(T::model, this->rng, TypeParam::min_manipulability);
    const auto qd = test::random_vector<N>(this->rng, 1.0);
    const auto e = this->eval_at(q);
    Eigen::Matrix<double, M, N> J_dot;
    jacobian_time_derivative(e.dJ, qd, J_dot);
    const double h = test::kGradientCheckStep;
    const auto numeric = ((this->eval_at(q + h * qd).J - this->eval_at(q - h * qd).J) / (2 * h)).eval();
    this->check("Jdot", test::relative_error(J_dot, numeric, kFloor));

    Eigen::Matrix<double, M, N> db_dq;
    bias_acceleration_derivative(T::model, e.frames, qd, db_dq);
    const auto numeric_db = test::central_difference_jacobian<M, N>(
        [&](const typename T::JointVector& x, typename T::TaskVector& out) {
          const auto ex = this->eval_at(x);
          Eigen::Matrix<double, M, N> Jd;
          jacobian_time_derivative(ex.dJ, qd, Jd);
          out = Jd * qd;
        },
        q);
    this->check("d(Jdot qd)/dq", test::relative_error(db_dq, numeric_db, kFloor));
  }
}

TYPED_TEST(Derivatives, TaskErrorJacobianMatchesFiniteDifferences)
{
  using T = TestFixture;
  constexpr int N = T::Dof;
  constexpr int M = T::TaskDim;
  for (int s = 0; s < kSamples; ++s) {
    const auto q = test::random_configuration(T::model, this->rng, TypeParam::min_manipulability);
    const auto ref = this->nearby_reference(q);
    const auto e = this->eval_at(q);
    Eigen::Matrix<double, M, N> de_dq;
    task_error_jacobian<N, M>(ref.pose, e.pose, e.J, de_dq);
    const auto numeric = test::central_difference_jacobian<M, N>(
        [&](const typename T::JointVector& x, typename T::TaskVector& out) { out = task_error<M>(ref.pose, this->eval_at(x).pose); },
        q);
    this->check("de/dq (task error)", test::relative_error(de_dq, numeric, kFloor));
  }
}

TYPED_TEST(Derivatives, PseudoInverseActionDerivativeMatchesFiniteDifferences)
{
  using T = TestFixture;
  constexpr int N = T::Dof;
  constexpr int M = T::TaskDim;
  // Undamped, and damped with a threshold above every sampled manipulability.
  const PseudoInverseSettings settings[2] = {{}, {10.0, 1e-2}};
  for (int variant = 0; variant < 2; ++variant) {
    const std::string tag = variant == 0 ? "" : " (damped)";
    for (int s = 0; s < kSamples; ++s) {
      const auto q = test::random_configuration(T::model, this->rng, TypeParam::min_manipulability);
      const auto r = test::random_vector<M>(this->rng, 1.0);
      const auto v = test::random_vector<N>(this->rng, 1.0);
      const auto e = this->eval_at(q, settings[variant]);
      ASSERT_EQ(e.pinv.status, variant == 0 ? PseudoInverseStatus::ok : PseudoInverseStatus::damped);
      Eigen::Matrix<double, N, N> d_action;
      pseudo_inverse_action_derivative(e.J, e.dJ, e.pinv, r, v, d_action);
      const auto numeric = test::central_difference_jacobian<N, N>(
          [&](const typename T::JointVector& x, typename T::JointVector& out) {
            const auto ex = this->eval_at(x, settings[variant]);
            out = ex.pinv.J_pinv * r + ex.pinv.nullspace * v;
          },
          q);
      this->check("d(J# r + N v)/dq (eqs. 10b, 10c)" + tag, test::relative_error(d_action, numeric, kFloor));
    }
  }
}

TYPED_TEST(Derivatives, VelocityIkDerivativesMatchFiniteDifferences)
{
  using T = TestFixture;
  constexpr int N = T::Dof;
  const IkGains gains;
  for (int s = 0; s < kSamples; ++s) {
    const auto q = test::random_configuration(T::model, this->rng, TypeParam::min_manipulability);
    const auto u = test::random_vector<N>(this->rng, 1.0);
    const auto ref = this->nearby_reference(q);
    const auto e = this->eval_at(q);
    Eigen::Matrix<double, N, N> df_dq;
    Eigen::Matrix<double, N, N> df_du;
    velocity_ik_derivatives(e, ref, u, gains, df_dq, df_du);
    const auto num_q = test::central_difference_jacobian<N, N>(
        [&](const typename T::JointVector& x, typename T::JointVector& out) { out = velocity_ik(this->eval_at(x), ref, u, gains); }, q);
    const auto num_u = test::central_difference_jacobian<N, N>(
        [&](const typename T::JointVector& x, typename T::JointVector& out) { out = velocity_ik(e, ref, x, gains); }, u);
    this->check("velocity f_IK df/dq (eq. 10a)", test::relative_error(df_dq, num_q, kFloor));
    this->check("velocity f_IK df/du (eq. 8)", test::relative_error(df_du, num_u, kFloor));
  }
}

TYPED_TEST(Derivatives, AccelerationIkDerivativesMatchFiniteDifferences)
{
  using T = TestFixture;
  constexpr int N = T::Dof;
  const IkGains gains;
  for (int s = 0; s < kSamples; ++s) {
    const auto q = test::random_configuration(T::model, this->rng, TypeParam::min_manipulability);
    const auto qd = test::random_vector<N>(this->rng, 1.0);
    const auto u = test::random_vector<N>(this->rng, 1.0);
    const auto ref = this->nearby_reference(q);
    const auto e = this->eval_at(q);
    Eigen::Matrix<double, N, N> df_dq;
    Eigen::Matrix<double, N, N> df_dqd;
    Eigen::Matrix<double, N, N> df_du;
    acceleration_ik_derivatives(T::model, e, qd, ref, u, gains, df_dq, df_dqd, df_du);
    const auto num_q = test::central_difference_jacobian<N, N>(
        [&](const typename T::JointVector& x, typename T::JointVector& out) { out = acceleration_ik(this->eval_at(x), qd, ref, u, gains); },
        q);
    const auto num_qd = test::central_difference_jacobian<N, N>(
        [&](const typename T::JointVector& x, typename T::JointVector& out) { out = acceleration_ik(e, x, ref, u, gains); }, qd);
    const auto num_u = test::central_difference_jacobian<N, N>(
        [&](const typename T::JointVector& x, typename T::JointVector& out) { out = acceleration_ik(e, qd, ref, x, gains); }, u);
    this->check("acceleration f_IK df/dq", test::relative_error(df_dq, num_q, kFloor));
    this->check("acceleration f_IK df/dqd", test::relative_error(df_dqd, num_qd, kFloor));
    this->check("acceleration f_IK df/du", test::relative_error(df_du, num_u, kFloor));
  }
}

TYPED_TEST(Derivatives, ObjectiveGradientsMatchFiniteDifferences)
{
  using T = TestFixture;
  constexpr int N = T::Dof;
  using Vec = Eigen::Matrix<double, N, 1>;
  for (int s = 0; s < kSamples; ++s) {
    // Spread wider than random_configuration so the soft joint-limit bands are entered.
    Vec q;
    for (int i = 0; i < N; ++i) {
      const auto k = static_cast<std::size_t>(i);
      q(i) = this->rng.uniform(T::model.q_min[k] + 0.01, T::model.q_max[k] - 0.01);
    }
    const auto u = test::random_vector<N>(this->rng, 1.0);
    const auto e = this->eval_at(q);
    Vec g;
    joint_limit_avoidance(T::model, q, 0.3, &g);
    this->check("l_Jla (eq. 24)", test::relative_error(g, test::central_difference_gradient<N>(
        [&](const Vec& x) { return joint_limit_avoidance(T::model, x, 0.3, nullptr); }, q), kFloor));
    comfort_pose(T::model, q, &g);
    this->check("l_Cmf (eq. 25)", test::relative_error(g, test::central_difference_gradient<N>(
        [&](const Vec& x) { return comfort_pose(T::model, x, nullptr); }, q), kFloor));
    control_penalty(u, &g);
    this->check("l_u (eq. 27)", test::relative_error(g, test::central_difference_gradient<N>(
        [&](const Vec& x) { return control_penalty(x, nullptr); }, u), kFloor));
    if (e.pinv.manipulability > 1e-3) {
      manipulability(e, &g);
      this->check("l_MM (eq. 28)", test::relative_error(g, test::central_difference_gradient<N>(
          [&](const Vec& x) { return this->eval_at(x).pinv.manipulability; }, q), kFloor));
    }
    const ObjectiveWeights w{4.0, 2.0, 1.0, -1.0, 0.3};
    Vec gq;
    Vec gu;
    stage_cost(T::model, e, u, w, &gq, &gu);
    this->check("weighted stage cost l(q,u), q", test::relative_error(gq, test::central_difference_gradient<N>(
        [&](const Vec& x) { return stage_cost(T::model, this->eval_at(x), u, w, nullptr, nullptr); }, q), kFloor));
    this->check("weighted stage cost l(q,u), u", test::relative_error(gu, test::central_difference_gradient<N>(
        [&](const Vec& x) { return stage_cost(T::model, e, x, w, nullptr, nullptr); }, u), kFloor));
  }
}

// Without a soft band (q_soft = 0) l_Jla is zero inside the limits, not NaN.
TEST(JointLimitAvoidance, WithoutASoftBandIsZeroInsideTheLimits)
{
  constexpr auto panda = models::panda();
  const Eigen::Matrix<double, 7, 1> q(panda.q_comfort.data());
  Eigen::Matrix<double, 7, 1> g;
  EXPECT_EQ(joint_limit_avoidance(panda, q, 0.0, &g), 0.0);
  EXPECT_EQ(g, (Eigen::Matrix<double, 7, 1>::Zero()));
}

}  // namespace
}  // namespace pkc
