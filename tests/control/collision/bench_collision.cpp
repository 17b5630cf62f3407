// Micro-benchmarks: one capsule-capsule distance, and the full Panda l_CA with its gradient
// against 4 obstacles. Reports medians over repetitions (Google Benchmark prints the machine).

#include "control/models/panda.hpp"
#include "control/objectives/collision_avoidance.hpp"

#include <benchmark/benchmark.h>

#include <Eigen/Geometry>

#include <array>
#include <cstddef>
#include <random>

namespace {

using namespace pkc;

constexpr std::size_t kPairs = 256;  // cycled so the branch predictor cannot learn one pair

void capsule_capsule_distance(benchmark::State& state)
{
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto point = [&] { return Eigen::Vector3d(u(rng), u(rng), u(rng)); };
  std::array<collision::Capsule, 2 * kPairs> capsules;
  for (auto& c : capsules) {
    c = collision::Capsule{point(), point(), 0.05};
  }
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(collision::distance(capsules[2 * i], capsules[2 * i + 1]));
    i = (i + 1) % kPairs;
  }
}
BENCHMARK(capsule_capsule_distance)->Repetitions(10)->ReportAggregatesOnly(true);

void capsule_box_distance(benchmark::State& state)
{
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto point = [&] { return Eigen::Vector3d(u(rng), u(rng), u(rng)); };
  std::array<collision::Capsule, kPairs> capsules;
  std::array<collision::RoundedBox, kPairs> boxes;
  for (std::size_t k = 0; k < kPairs; ++k) {
    capsules[k] = collision::Capsule{point(), point(), 0.05};
    boxes[k].centre = 0.3 * point();
    boxes[k].rotation = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    boxes[k].half_extents = {0.2, 0.1, 0.15};
  }
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(collision::distance(capsules[i], boxes[i]));
    i = (i + 1) % kPairs;
  }
}
BENCHMARK(capsule_box_distance)->Repetitions(10)->ReportAggregatesOnly(true);

// Panda at the comfort pose with two spheres, a capsule and a rounded box within reach, so most
// link-obstacle pairs (24 in all) are evaluated and several are active.
void panda_collision_avoidance_with_gradient(benchmark::State& state)
{
  constexpr auto model = models::panda();
  Eigen::Matrix<double, 7, 1> q;
  for (int k = 0; k < 7; ++k) {
    q(k) = model.q_comfort[static_cast<std::size_t>(k)];
  }
  FrameKinematics<7> frames;
  forward_kinematics(model, q, frames);
  collision::CollisionWorld<4, 8> world;
  (void)world.add(collision::Obstacle::of(collision::Sphere{{0.45, 0.1, 0.55}, 0.05}));
  (void)world.add(collision::Obstacle::of(collision::Sphere{{0.0, 0.25, 0.6}, 0.08}, {0.0, -0.1, 0.0}));
  (void)world.add(collision::Obstacle::of(collision::Capsule{{0.3, -0.2, 0.3}, {0.3, -0.2, 0.9}, 0.04}));
  collision::RoundedBox table;
  table.centre = {0.5, 0.0, 0.3};
  table.half_extents = {0.3, 0.4, 0.02};
  table.radius = 0.01;
  (void)world.add(collision::Obstacle::of(table));
  const CollisionAvoidanceSettings settings;
  Eigen::Matrix<double, 7, 1> gradient;
  for (auto _ : state) {
    benchmark::DoNotOptimize(collision_avoidance_cost(model, frames, world, 0.5, settings, &gradient));
    benchmark::DoNotOptimize(gradient.data());
  }
  state.counters["l_CA"] = collision_avoidance_cost(model, frames, world, 0.5, settings, nullptr);
}
BENCHMARK(panda_collision_avoidance_with_gradient)->Repetitions(10)->ReportAggregatesOnly(true);

}  // namespace

BENCHMARK_MAIN();
