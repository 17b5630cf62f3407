#pragma once
// Differential inverse kinematics with nullspace control u (Automatic Supervisory Control; RMRC is
// u = 0), on velocity level (seed eq. 1) and acceleration level (eq. 2), with drift compensation,
// and the analytic partial derivatives of the right-hand side f_IK (eqs. 8, 10a) that the
// shooting sensitivities, the collocation Jacobian and the costate equations are built from.

#include "control/ik/chain_evaluation.hpp"
#include "control/trajectory/task_reference.hpp"

#include <Eigen/Core>

#include <type_traits>

namespace pkc {

// Non-deducing alias: N comes from the evaluation, so u and qd may be any Eigen expression.
template <int N>
using Vector = std::type_identity_t<Eigen::Matrix<double, N, 1>>;

struct IkGains {
  double K = 5.0;        // velocity-level drift compensation [1/s]
  double Kp = 25.0;      // acceleration level, position error [1/s^2]
  double Kd = 10.0;      // acceleration level, velocity error [1/s]
  double k_null = 5.0;   // acceleration level, nullspace damping k [1/s]
};

// wd_eff = wd_dot + K (w_d - w)
template <int N, int M>
Eigen::Matrix<double, M, 1> effective_task_velocity(const ChainEvaluation<N, M>& eval, const TaskReference<M>& ref,
                                                    const IkGains& gains)
{
  return ref.velocity + gains.K * task_error<M>(ref.pose, eval.pose);
}

// Seed eq. (1): qd = J# wd_eff + N u.
template <int N, int M>
Eigen::Matrix<double, N, 1> velocity_ik(const ChainEvaluation<N, M>& eval, const TaskReference<M>& ref,
                                        const Vector<N>& u, const IkGains& gains)
{
  Eigen::Matrix<double, N, 1> qd;
  qd.noalias() = eval.pinv.J_pinv * effective_task_velocity(eval, ref, gains);
  qd.noalias() += eval.pinv.nullspace * u;
  return qd;
}

// Seed eq. (10a): df/dq_i = dJ#_i wd_eff + dN_i u + J# K de/dq_i; eq. (8): df/du = N.
// The task-error term is analytic (quaternion propagation), not a forward difference as in the seed.
template <int N, int M>
void velocity_ik_derivatives(const ChainEvaluation<N, M>& eval, const TaskReference<M>& ref,
                             const Vector<N>& u, const IkGains& gains,
                             Eigen::Matrix<double, N, N>& df_dq, Eigen::Matrix<double, N, N>& df_du)
{
  const Eigen::Matrix<double, M, 1> w_eff = effective_task_velocity(eval, ref, gains);
  Eigen::Matrix<double, M, N> de_dq;
  task_error_jacobian<N, M>(ref.pose, eval.pose, eval.J, de_dq);
  pseudo_inverse_action_derivative(eval.J, eval.dJ, eval.pinv, w_eff, u, df_dq);
  df_dq.noalias() += gains.K * eval.pinv.J_pinv * de_dq;
  df_du = eval.pinv.nullspace;
}

// wdd_eff - Jdot qd = wd_ddot + Kd (wd_dot - J qd) + Kp (w_d - w) - Jdot qd
template <int N, int M>
Eigen::Matrix<double, M, 1> effective_task_acceleration(const ChainEvaluation<N, M>& eval,
                                                        const Vector<N>& qd,
                                                        const TaskReference<M>& ref, const IkGains& gains)
{
  Eigen::Matrix<double, M, N> J_dot;
  jacobian_time_derivative(eval.dJ, qd, J_dot);
  Eigen::Matrix<double, M, 1> a = ref.acceleration + gains.Kp * task_error<M>(ref.pose, eval.pose);
  a.noalias() += gains.Kd * (ref.velocity - eval.J * qd);
  a.noalias() -= J_dot * qd;
  return a;
}

// Seed eq. (2): qdd = J# (wdd_eff - Jdot qd) + N (u - k qd). Needs eval with first-order derivatives (Jdot).
template <int N, int M>
Eigen::Matrix<double, N, 1> acceleration_ik(const ChainEvaluation<N, M>& eval, const Vector<N>& qd,
                                            const TaskReference<M>& ref, const Vector<N>& u,
                                            const IkGains& gains)
{
  Eigen::Matrix<double, N, 1> qdd;
  qdd.noalias() = eval.pinv.J_pinv * effective_task_acceleration(eval, qd, ref, gains);
  qdd.noalias() += eval.pinv.nullspace * (u - gains.k_null * qd);
  return qdd;
}

// Partial derivatives of eq. (2) w.r.t. q, qd and u, all analytic (including d(Jdot qd)/dq).
template <int N, int M, int C>
void acceleration_ik_derivatives(const RobotModel<N, M, C>& model, const ChainEvaluation<N, M>& eval,
                                 const Vector<N>& qd, const TaskReference<M>& ref,
                                 const Vector<N>& u, const IkGains& gains,
                                 Eigen::Matrix<double, N, N>& df_dq, Eigen::Matrix<double, N, N>& df_dqd,
                                 Eigen::Matrix<double, N, N>& df_du)
{
  const Eigen::Matrix<double, M, 1> a = effective_task_acceleration(eval, qd, ref, gains);
  const Eigen::Matrix<double, N, 1> v_null = u - gains.k_null * qd;
  Eigen::Matrix<double, M, N> de_dq;
  task_error_jacobian<N, M>(ref.pose, eval.pose, eval.J, de_dq);
  Eigen::Matrix<double, M, N> db_dq;
  bias_acceleration_derivative(model, eval.frames, qd, db_dq);

  // d a / dq_i = Kp de/dq_i - Kd dJ_i qd - d(Jdot qd)/dq_i
  Eigen::Matrix<double, M, N> da_dq = gains.Kp * de_dq - db_dq;
  // d(Jdot qd)/dqd_l = dJ_l qd + Jdot e_l  (Jdot qd is quadratic in qd)
  Eigen::Matrix<double, M, N> db_dqd;
  jacobian_time_derivative(eval.dJ, qd, db_dqd);
  for (int i = 0; i < N; ++i) {
    const Eigen::Matrix<double, M, 1> dJ_qd = eval.dJ[i] * qd;
    da_dq.col(i) -= gains.Kd * dJ_qd;
    db_dqd.col(i) += dJ_qd;
  }
  pseudo_inverse_action_derivative(eval.J, eval.dJ, eval.pinv, a, v_null, df_dq);
  df_dq.noalias() += eval.pinv.J_pinv * da_dq;
  Eigen::Matrix<double, M, N> da_dqd = -gains.Kd * eval.J - db_dqd;
  df_dqd.noalias() = eval.pinv.J_pinv * da_dqd;
  df_dqd -= gains.k_null * eval.pinv.nullspace;
  df_du = eval.pinv.nullspace;
}

}  // namespace pkc
