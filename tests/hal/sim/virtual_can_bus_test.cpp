#include "hal/sim/virtual_can_bus.hpp"

#include <gtest/gtest.h>

namespace pkc::hal::sim {
namespace {

CanFrame frame(std::uint32_t id, std::uint8_t length = 0)
{
  CanFrame f;
  f.id = id;
  f.length = length;
  return f;
}

std::int64_t exact_ns(const CanFrame& f, const canopen::BusBitrate& rate)
{
  return canopen::frame_duration_ns(canopen::frame_bits(f, canopen::Stuffing::exact), rate);
}

TEST(VirtualCanBus, DeliversAtTheEndOfTheFrameToOtherEndpointsOnly)
{
  VirtualCanBus bus({500'000, 0});
  VirtualCanEndpoint& a = bus.add_endpoint();
  VirtualCanEndpoint& b = bus.add_endpoint();
  const CanFrame sent = frame(0x000, 0);
  ASSERT_EQ(a.send(sent), CanIoResult::ok);
  // id 0, no data: 53 bits (see FrameBits.AllZeroFrameHasAStuffBitEveryFiveBits) at 2 us.
  ASSERT_EQ(exact_ns(sent, bus.bitrate()), 106'000);
  bus.advance_to(105'999);
  CanFrame got;
  EXPECT_EQ(b.receive(got), CanIoResult::would_block);
  bus.advance_to(106'000);
  ASSERT_EQ(b.receive(got), CanIoResult::ok);
  EXPECT_EQ(got.timestamp_ns, 106'000);
  EXPECT_EQ(a.receive(got), CanIoResult::would_block);
}

TEST(VirtualCanBus, LowestIdentifierWinsArbitration)
{
  VirtualCanBus bus({1'000'000, 0});
  VirtualCanEndpoint& low = bus.add_endpoint();
  VirtualCanEndpoint& high = bus.add_endpoint();
  VirtualCanEndpoint& listener = bus.add_endpoint();
  ASSERT_EQ(high.send(frame(0x181, 6)), CanIoResult::ok);
  ASSERT_EQ(low.send(frame(0x080)), CanIoResult::ok);
  bus.advance_to(1'000'000);
  CanFrame first;
  CanFrame second;
  ASSERT_EQ(listener.receive(first), CanIoResult::ok);
  ASSERT_EQ(listener.receive(second), CanIoResult::ok);
  EXPECT_EQ(first.id, 0x080u);
  EXPECT_EQ(second.id, 0x181u);
  // Back to back: the second frame starts when the first ends.
  EXPECT_EQ(second.timestamp_ns, first.timestamp_ns + exact_ns(frame(0x181, 6), bus.bitrate()));
}

TEST(VirtualCanBus, StandardFrameBeatsExtendedWithTheSameBaseId)
{
  CanFrame standard = frame(0x123);
  CanFrame extended = frame(0x123u << 18);
  extended.extended = true;
  EXPECT_LT(arbitration_key(standard), arbitration_key(extended));
  CanFrame remote = standard;
  remote.remote = true;
  EXPECT_LT(arbitration_key(standard), arbitration_key(remote));
  EXPECT_LT(arbitration_key(remote), arbitration_key(extended));
}

TEST(VirtualCanBus, EachEndpointSendsInFifoOrder)
{
  VirtualCanBus bus({1'000'000, 0});
  VirtualCanEndpoint& master = bus.add_endpoint();
  VirtualCanEndpoint& drive = bus.add_endpoint();
  ASSERT_EQ(master.send(frame(0x201, 6)), CanIoResult::ok);
  ASSERT_EQ(master.send(frame(0x080)), CanIoResult::ok);  // higher priority, queued behind
  bus.advance_to(1'000'000);
  CanFrame f;
  ASSERT_EQ(drive.receive(f), CanIoResult::ok);
  EXPECT_EQ(f.id, 0x201u);
  ASSERT_EQ(drive.receive(f), CanIoResult::ok);
  EXPECT_EQ(f.id, 0x080u);
}

TEST(VirtualCanBus, FdDataPhaseRunsAtTheDataBitrate)
{
  VirtualCanBus bus({1'000'000, 5'000'000});
  VirtualCanEndpoint& a = bus.add_endpoint();
  VirtualCanEndpoint& b = bus.add_endpoint();
  CanFrame fd = frame(0x000, 0);
  fd.fd = true;
  fd.bitrate_switch = true;
  ASSERT_EQ(a.send(fd), CanIoResult::ok);
  bus.advance_to(1'000'000);
  CanFrame got;
  ASSERT_EQ(b.receive(got), CanIoResult::ok);
  // 32 nominal bits at 1 us + 32 data bits at 0.2 us (FrameBits.FdAllZeroHeaderCountsFixedStuffBits).
  EXPECT_EQ(got.timestamp_ns, 32'000 + 6'400);
}

TEST(VirtualCanBus, RefusesFdFramesOnAClassicBus)
{
  VirtualCanBus bus({1'000'000, 0});
  CanFrame fd = frame(0x100, 12);
  fd.fd = true;
  EXPECT_EQ(bus.add_endpoint().send(fd), CanIoResult::not_supported);
}

TEST(VirtualCanBus, DropsAndDelaysInjectedFrames)
{
  VirtualCanBus bus({1'000'000, 0});
  VirtualCanEndpoint& a = bus.add_endpoint();
  VirtualCanEndpoint& b = bus.add_endpoint();
  bus.inject(FrameFault{0x181, 1, 1, FrameFaultAction::drop, 0});
  bus.inject(FrameFault{0x182, 0, 1, FrameFaultAction::delay, 3'000'000});
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(a.send(frame(0x181, 2)), CanIoResult::ok);
  }
  ASSERT_EQ(a.send(frame(0x182, 2)), CanIoResult::ok);
  bus.advance_to(2'000'000);
  int count_181 = 0;
  CanFrame f;
  while (b.receive(f) == CanIoResult::ok) {
    EXPECT_EQ(f.id, 0x181u);
    ++count_181;
  }
  EXPECT_EQ(count_181, 2);  // the second of three was dropped
  bus.advance_to(4'000'000);
  ASSERT_EQ(b.receive(f), CanIoResult::ok);
  EXPECT_EQ(f.id, 0x182u);
  EXPECT_GT(f.timestamp_ns, 3'000'000);
  EXPECT_EQ(bus.statistics().dropped, 1u);
  EXPECT_EQ(bus.statistics().delayed, 1u);
}

TEST(VirtualCanBus, BusOffEndpointCannotSendUntilRecovered)
{
  VirtualCanBus bus({1'000'000, 0});
  VirtualCanEndpoint& a = bus.add_endpoint();
  bus.add_endpoint();
  ASSERT_EQ(a.send(frame(0x100)), CanIoResult::ok);
  bus.set_bus_off(0, true);
  EXPECT_EQ(a.status().state, CanBusState::bus_off);
  EXPECT_EQ(a.send(frame(0x100)), CanIoResult::bus_off);
  EXPECT_EQ(a.pending_tx(), 0u);  // queue flushed
  bus.set_bus_off(0, false);
  EXPECT_EQ(a.send(frame(0x100)), CanIoResult::ok);
}

TEST(VirtualCanBus, BusyTimeMatchesTheSumOfFrameDurations)
{
  VirtualCanBus bus({1'000'000, 0});
  VirtualCanEndpoint& a = bus.add_endpoint();
  bus.add_endpoint();
  std::int64_t expected = 0;
  for (std::uint32_t id = 0x181; id < 0x188; ++id) {
    CanFrame f = frame(id, 8);
    f.data[0] = static_cast<std::uint8_t>(id);
    ASSERT_EQ(a.send(f), CanIoResult::ok);
    expected += exact_ns(f, bus.bitrate());
  }
  bus.advance_to(10'000'000);
  EXPECT_EQ(bus.statistics().busy_ns, expected);
  EXPECT_EQ(bus.statistics().frames, 7u);
}

}  // namespace
}  // namespace pkc::hal::sim
