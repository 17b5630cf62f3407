#pragma once
// Reproducible random pairs of segments, including the degenerate configurations the distance
// code must survive: parallel, collinear and overlapping, zero length, crossing, near parallel.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <random>

namespace pkc::collision::test {

enum class SegmentCase { generic, parallel, collinear, zero_length, both_zero_length, crossing, near_parallel, count };

struct SegmentPair {
  Eigen::Vector3d a0, a1, b0, b1;
};

class ShapeSampler {
public:
  explicit ShapeSampler(unsigned seed) : rng_(seed) {}

  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }

  Eigen::Vector3d point(double extent = 1.0)
  {
    return Eigen::Vector3d(uniform(-extent, extent), uniform(-extent, extent), uniform(-extent, extent));
  }

  Eigen::Vector3d direction()
  {
    std::normal_distribution<double> g(0.0, 1.0);
    return Eigen::Vector3d(g(rng_), g(rng_), g(rng_)).normalized();
  }

  Eigen::Matrix3d rotation()
  {
    std::normal_distribution<double> g(0.0, 1.0);
    return Eigen::Quaterniond(g(rng_), g(rng_), g(rng_), g(rng_)).normalized().toRotationMatrix();
  }

  SegmentPair segments(SegmentCase c)
  {
    SegmentPair s{point(), point(), point(), point()};
    const Eigen::Vector3d u = direction();
    switch (c) {
    case SegmentCase::generic:
      break;
    case SegmentCase::parallel: {
      const Eigen::Vector3d offset = point(0.3);
      s.a1 = s.a0 + uniform(0.1, 1.0) * u;
      s.b0 = s.a0 + offset + uniform(-0.8, 0.8) * u;
      s.b1 = s.b0 + uniform(-1.0, 1.0) * u;
      break;
    }
    case SegmentCase::collinear:
      s.a1 = s.a0 + uniform(0.1, 1.0) * u;
      s.b0 = s.a0 + uniform(-0.8, 0.8) * u;
      s.b1 = s.b0 + uniform(-1.0, 1.0) * u;
      break;
    case SegmentCase::zero_length:
      s.b1 = s.b0;
      break;
    case SegmentCase::both_zero_length:
      s.a1 = s.a0;
      s.b1 = s.b0;
      break;
    case SegmentCase::crossing: {
      const Eigen::Vector3d x = point(0.5);
      const Eigen::Vector3d v = direction();
      s.a0 = x - uniform(0.05, 1.0) * u;
      s.a1 = x + uniform(0.05, 1.0) * u;
      s.b0 = x - uniform(0.05, 1.0) * v;
      s.b1 = x + uniform(0.05, 1.0) * v;
      break;
    }
    case SegmentCase::near_parallel: {
      const Eigen::Vector3d tilt = u.cross(direction()).normalized() * std::pow(10.0, uniform(-9.0, -3.0));
      s.a1 = s.a0 + uniform(0.1, 1.0) * u;
      s.b0 = s.a0 + point(0.2) + uniform(-0.8, 0.8) * u;
      s.b1 = s.b0 + uniform(0.1, 1.0) * (u + tilt);
      break;
    }
    case SegmentCase::count:
      break;
    }
    return s;
  }

private:
  std::mt19937_64 rng_;
};

}  // namespace pkc::collision::test
