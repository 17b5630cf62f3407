#pragma once
// Gradients of link distances with respect to the joint angles.
//
// With the witnesses held fixed (envelope theorem: they minimise the distance, so their own
// motion contributes nothing to first order), the link witness p = (1 - t) O_from + t O_to
// moves with dp/dq = (1 - t) J_p(O_from) + t J_p(O_to), and dd/dq = -n^T dp/dq for the link as
// volume A (n points from A to B). Where the distance is not differentiable the formula still
// returns one element of its generalised gradient, chosen by the witness conventions:
// coincident core witnesses (normal from witness_normal.hpp), parallel segments (middle of the
// overlap: the mean of the one-sided derivatives), a segment parallel to a box face (the middle
// of the flat interval, likewise), several nearest box faces (the first axis).

#include "control/collision/shapes.hpp"
#include "control/collision/signed_distance.hpp"
#include "control/kinematics/forward_kinematics.hpp"
#include "control/robot_model.hpp"

#include <Eigen/Core>

#include <cstddef>

namespace pkc::collision {

template <int N>
Capsule link_capsule(const FrameKinematics<N>& frames, const LinkCapsule& link)
{
  return Capsule{frames.origin[static_cast<std::size_t>(link.from_frame)],
                 frames.origin[static_cast<std::size_t>(link.to_frame)], link.radius};
}

// dp/dq of the point at parameter t on the link's segment.
template <int N>
Eigen::Matrix<double, 3, N> link_point_jacobian(const FrameKinematics<N>& frames, const LinkCapsule& link, double t)
{
  const Eigen::Vector3d& o_from = frames.origin[static_cast<std::size_t>(link.from_frame)];
  const Eigen::Vector3d& o_to = frames.origin[static_cast<std::size_t>(link.to_frame)];
  return (1.0 - t) * point_jacobian(frames, link.from_frame, o_from) + t * point_jacobian(frames, link.to_frame, o_to);
}

// dd/dq for d = distance(link capsule as A, a fixed obstacle as B).
template <int N>
Eigen::Matrix<double, N, 1> link_obstacle_distance_gradient(const FrameKinematics<N>& frames, const LinkCapsule& link,
                                                            const SignedDistance& d)
{
  return -(link_point_jacobian(frames, link, d.t_a).transpose() * d.normal);
}

// dd/dq for d = distance(link_a as A, link_b as B), both moving with the chain.
template <int N>
Eigen::Matrix<double, N, 1> link_link_distance_gradient(const FrameKinematics<N>& frames, const LinkCapsule& link_a,
                                                        const LinkCapsule& link_b, const SignedDistance& d)
{
  return (link_point_jacobian(frames, link_b, d.t_b) - link_point_jacobian(frames, link_a, d.t_a)).transpose() *
         d.normal;
}

}  // namespace pkc::collision
