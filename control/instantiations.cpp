// Explicit instantiations of the control templates for the project's robot models, so that the
// core's own build rules (no exceptions, no RTTI, -Werror, no heap symbols on Cortex-M7) are
// checked on real object code rather than on uninstantiated templates.

#include "control/ik/differential_ik.hpp"
#include "control/models/panda.hpp"
#include "control/models/planar4.hpp"
#include "control/objectives/stage_cost.hpp"
#include "control/trajectory/straight_line.hpp"

namespace pkc {

#define PKC_INSTANTIATE_CONTROL(N, M, C)                                                                          \
  template void forward_kinematics<N, M, C>(const RobotModel<N, M, C>&, const Eigen::Matrix<double, N, 1>&,      \
                                            FrameKinematics<N>&);                                                 \
  template PseudoInverseStatus evaluate_chain<N, M, C>(const RobotModel<N, M, C>&,                               \
                                                       const Eigen::Matrix<double, N, 1>&,                        \
                                                       const PseudoInverseSettings&, Derivatives,                 \
                                                       ChainEvaluation<N, M>&);                                   \
  template Eigen::Matrix<double, N, 1> velocity_ik<N, M>(const ChainEvaluation<N, M>&, const TaskReference<M>&,  \
                                                         const Eigen::Matrix<double, N, 1>&, const IkGains&);     \
  template void velocity_ik_derivatives<N, M>(const ChainEvaluation<N, M>&, const TaskReference<M>&,             \
                                              const Eigen::Matrix<double, N, 1>&, const IkGains&,                 \
                                              Eigen::Matrix<double, N, N>&, Eigen::Matrix<double, N, N>&);        \
  template Eigen::Matrix<double, N, 1> acceleration_ik<N, M>(const ChainEvaluation<N, M>&,                       \
                                                             const Eigen::Matrix<double, N, 1>&,                  \
                                                             const TaskReference<M>&,                             \
                                                             const Eigen::Matrix<double, N, 1>&, const IkGains&); \
  template void acceleration_ik_derivatives<N, M, C>(                                                            \
      const RobotModel<N, M, C>&, const ChainEvaluation<N, M>&, const Eigen::Matrix<double, N, 1>&,             \
      const TaskReference<M>&, const Eigen::Matrix<double, N, 1>&, const IkGains&, Eigen::Matrix<double, N, N>&, \
      Eigen::Matrix<double, N, N>&, Eigen::Matrix<double, N, N>&);                                                \
  template double stage_cost<N, M, C>(const RobotModel<N, M, C>&, const ChainEvaluation<N, M>&,                  \
                                      const Eigen::Matrix<double, N, 1>&, const ObjectiveWeights&,                \
                                      Eigen::Matrix<double, N, 1>*, Eigen::Matrix<double, N, 1>*);                \
  template class StraightLineTrajectory<M>;

PKC_INSTANTIATE_CONTROL(7, 6, 6)
PKC_INSTANTIATE_CONTROL(4, 2, 4)

#undef PKC_INSTANTIATE_CONTROL

}  // namespace pkc
