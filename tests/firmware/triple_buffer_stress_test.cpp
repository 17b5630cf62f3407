// Two threads on one TripleBuffer (run under ThreadSanitizer by the tsan preset): every value the
// reader takes is one the writer wrote whole, and values never go back in time.

#include "control/pkc/nullspace_plan.hpp"
#include "firmware/buffers/triple_buffer.hpp"
#include "firmware/tasks/state_snapshot.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <thread>

namespace pkc::firmware {
namespace {

using Plan = NullspacePlan<7, 16>;
constexpr std::uint32_t kWrites = 100'000;

// Every field a function of the sequence number, so a mix of two writes is detectable.
void fill(Plan& p, std::uint32_t seq)
{
  p.sequence = seq;
  p.start_ns = static_cast<std::int64_t>(seq) * 3;
  p.node_count = 16;
  for (std::size_t k = 0; k < 16; ++k) {
    for (int i = 0; i < 7; ++i) {
      p.u[k](i) = static_cast<double>(seq) + 0.001 * static_cast<double>(k * 7 + static_cast<std::size_t>(i));
    }
  }
}

bool whole(const Plan& p)
{
  if (p.start_ns != static_cast<std::int64_t>(p.sequence) * 3 || p.node_count != 16) {
    return false;
  }
  for (std::size_t k = 0; k < 16; ++k) {
    for (int i = 0; i < 7; ++i) {
      if (p.u[k](i) != static_cast<double>(p.sequence) + 0.001 * static_cast<double>(k * 7 + static_cast<std::size_t>(i))) {
        return false;
      }
    }
  }
  return true;
}

TEST(TripleBufferStress, ReaderNeverSeesATornOrOlderPlan)
{
  Plan initial;
  fill(initial, 0);
  TripleBuffer<Plan> buffer(initial);
  std::thread writer([&buffer] {
    for (std::uint32_t seq = 1; seq <= kWrites; ++seq) {
      fill(buffer.back(), seq);
      buffer.publish();
    }
  });
  std::uint32_t last = 0;
  std::uint32_t taken = 0;
  std::uint32_t torn = 0;
  std::uint32_t backwards = 0;
  while (last < kWrites) {
    if (buffer.update()) {
      ++taken;
      const Plan& p = buffer.front();
      torn += whole(p) ? 0U : 1U;
      backwards += p.sequence > last ? 0U : 1U;
      last = p.sequence;
    }
  }
  writer.join();
  EXPECT_EQ(torn, 0U);
  EXPECT_EQ(backwards, 0U);
  EXPECT_GT(taken, 0U);
}

TEST(TripleBufferStress, ReaderNeverSeesATornSnapshot)
{
  TripleBuffer<StateSnapshot<7>> buffer;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (std::uint64_t tick = 1; tick <= kWrites; ++tick) {
      StateSnapshot<7>& s = buffer.back();
      s.tick = tick;
      s.t_ns = static_cast<std::int64_t>(tick) * 1'000'000;
      s.command.q.setConstant(static_cast<double>(tick));
      s.command.qd.setConstant(-static_cast<double>(tick));
      buffer.publish();
    }
    done.store(true, std::memory_order_release);
  });
  std::uint64_t torn = 0;
  std::uint64_t last = 0;
  const auto check = [&](const StateSnapshot<7>& s) {
    const auto v = static_cast<double>(s.tick);
    const bool whole = s.t_ns == static_cast<std::int64_t>(s.tick) * 1'000'000 && (s.command.q.array() == v).all() &&
                       (s.command.qd.array() == -v).all();
    torn += whole && s.tick > last ? 0U : 1U;
    last = s.tick;
  };
  for (;;) {
    const bool writer_done = done.load(std::memory_order_acquire);
    if (buffer.update()) {
      check(buffer.front());
    }
    if (writer_done) {
      if (buffer.update()) {
        check(buffer.front());
      }
      break;
    }
  }
  writer.join();
  EXPECT_EQ(torn, 0U);
  EXPECT_EQ(last, kWrites);
}

}  // namespace
}  // namespace pkc::firmware
