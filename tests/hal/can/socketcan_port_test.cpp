// SocketCanPort's I/O path, driven through its file-descriptor seam: one end of an AF_UNIX
// SOCK_SEQPACKET socketpair stands in for the raw CAN socket and carries the same
// struct can_frame / canfd_frame records the kernel exchanges with CAN_RAW.

#include "hal/can/socketcan_port.hpp"

#include "hal/can/can_clock.hpp"

#include <gtest/gtest.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <linux/can.h>
#include <linux/can/error.h>
#include <sys/socket.h>
#include <thread>
#include <unistd.h>

namespace pkc::hal {
namespace {

class SocketCanSeam : public ::testing::Test {
protected:
  void SetUp() override { ASSERT_EQ(socketpair(AF_UNIX, SOCK_SEQPACKET, 0, fds_), 0) << std::strerror(errno); }
  void TearDown() override
  {
    if (fds_[1] >= 0) {
      ::close(fds_[1]);
    }
  }
  // Hands the port end to a port; the port closes it.
  int port_fd()
  {
    const int fd = fds_[0];
    fds_[0] = -1;
    return fd;
  }
  void bus_writes(const void* record, std::size_t size)
  {
    ASSERT_EQ(::send(fds_[1], record, size, 0), static_cast<ssize_t>(size)) << std::strerror(errno);
  }
  void bus_writes(const can_frame& f) { bus_writes(&f, sizeof(f)); }
  void bus_writes(const canfd_frame& f) { bus_writes(&f, sizeof(f)); }
  ssize_t bus_reads(canfd_frame& f) { return ::recv(fds_[1], &f, sizeof(f), MSG_DONTWAIT); }
  void close_bus_end()
  {
    ::close(fds_[1]);
    fds_[1] = -1;
  }

  int fds_[2]{-1, -1};
};

can_frame error_frame(canid_t error_class, std::uint8_t controller = 0, std::uint8_t tec = 0, std::uint8_t rec = 0)
{
  can_frame f{};
  f.can_id = CAN_ERR_FLAG | error_class;
  f.len = CAN_ERR_DLC;
  f.data[1] = controller;
  f.data[6] = tec;
  f.data[7] = rec;
  return f;
}

TEST(SocketCanInterface, CarriesFdOnAnFdOrACanXlMtuOnly)
{
  EXPECT_FALSE(interface_mtu_carries_fd(16));  // CAN_MTU: classic only
  EXPECT_TRUE(interface_mtu_carries_fd(72));   // CANFD_MTU
  EXPECT_FALSE(interface_mtu_carries_fd(75));
  EXPECT_TRUE(interface_mtu_carries_fd(76));    // CANXL_MIN_MTU
  EXPECT_TRUE(interface_mtu_carries_fd(2060));  // CANXL_MTU = CANXL_MAX_MTU
  EXPECT_FALSE(interface_mtu_carries_fd(2061));
}

TEST_F(SocketCanSeam, ReceivesAClassicFrameWithAKernelTimestamp)
{
  SocketCanPort port(port_fd(), {});
  can_frame f{};
  f.can_id = 0x181;
  f.len = 3;
  f.data[0] = 0x37;
  f.data[1] = 0x06;
  f.data[2] = 0xFF;
  const std::int64_t before = realtime_now_ns();
  bus_writes(f);
  // The wait tells the kernel's stamp (taken when the datagram is queued) from the stamp
  // receive() falls back to without one (taken when it reads).
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const std::int64_t before_receive = realtime_now_ns();
  CanFrame received;
  ASSERT_EQ(port.receive(received), CanIoResult::ok);
  EXPECT_EQ(received.id, 0x181U);
  EXPECT_FALSE(received.extended);
  EXPECT_FALSE(received.remote);
  EXPECT_FALSE(received.fd);
  ASSERT_EQ(received.length, 3);
  EXPECT_EQ(received.data[0], 0x37);
  EXPECT_EQ(received.data[2], 0xFF);
  // SO_TIMESTAMPNS stamps on CLOCK_REALTIME when the datagram is queued: before the wait.
  EXPECT_GE(received.timestamp_ns, before);
  EXPECT_LE(received.timestamp_ns, before_receive);
  EXPECT_EQ(port.status().rx_frames, 1U);
}

TEST_F(SocketCanSeam, DecodesExtendedAndRemoteFlags)
{
  SocketCanPort port(port_fd(), {});
  can_frame f{};
  f.can_id = 0x12345678U | CAN_EFF_FLAG | CAN_RTR_FLAG;
  f.len = 4;
  bus_writes(f);
  CanFrame received;
  ASSERT_EQ(port.receive(received), CanIoResult::ok);
  EXPECT_EQ(received.id, 0x12345678U);
  EXPECT_TRUE(received.extended);
  EXPECT_TRUE(received.remote);
  EXPECT_EQ(received.length, 4);
}

TEST_F(SocketCanSeam, ReportsWouldBlockWhenNothingIsWaiting)
{
  SocketCanPort port(port_fd(), {});
  CanFrame received;
  EXPECT_EQ(port.receive(received), CanIoResult::would_block);
  EXPECT_EQ(port.status().rx_frames, 0U);
}

TEST_F(SocketCanSeam, SendsAClassicFrameAsOneCanFrameRecord)
{
  SocketCanPort port(port_fd(), {});
  CanFrame f;
  f.id = 0x1ABCDE;
  f.extended = true;
  f.length = 2;
  f.data[0] = 0xAA;
  f.data[1] = 0x55;
  ASSERT_EQ(port.send(f), CanIoResult::ok);
  canfd_frame raw{};
  ASSERT_EQ(bus_reads(raw), static_cast<ssize_t>(CAN_MTU));
  EXPECT_EQ(raw.can_id, 0x1ABCDEU | CAN_EFF_FLAG);
  EXPECT_EQ(raw.len, 2);
  EXPECT_EQ(raw.data[0], 0xAA);
  EXPECT_EQ(raw.data[1], 0x55);
  EXPECT_EQ(port.status().tx_frames, 1U);
}

TEST_F(SocketCanSeam, SendsAndReceivesFdFramesWhenFdIsOn)
{
  SocketCanPort port(port_fd(), {.fd = true});
  EXPECT_TRUE(port.supports_fd());
  CanFrame f;
  f.id = 0x201;
  f.fd = true;
  f.bitrate_switch = true;
  f.length = 48;
  for (std::uint8_t i = 0; i < 48; ++i) {
    f.data[i] = i;
  }
  ASSERT_EQ(port.send(f), CanIoResult::ok);
  canfd_frame raw{};
  ASSERT_EQ(bus_reads(raw), static_cast<ssize_t>(CANFD_MTU));
  EXPECT_EQ(raw.can_id, 0x201U);
  EXPECT_EQ(raw.len, 48);
  EXPECT_EQ(raw.flags, CANFD_BRS);
  EXPECT_EQ(raw.data[47], 47);

  raw.can_id = 0x181;
  raw.flags = CANFD_BRS | CANFD_ESI;
  raw.len = 12;
  bus_writes(raw);
  CanFrame received;
  ASSERT_EQ(port.receive(received), CanIoResult::ok);
  EXPECT_TRUE(received.fd);
  EXPECT_TRUE(received.bitrate_switch);
  EXPECT_TRUE(received.error_state_indicator);
  EXPECT_EQ(received.length, 12);
  EXPECT_EQ(received.data[11], 11);
}

TEST_F(SocketCanSeam, RefusesFdFramesOnAClassicPort)
{
  SocketCanPort port(port_fd(), {});
  CanFrame f;
  f.fd = true;
  f.length = 12;
  EXPECT_EQ(port.send(f), CanIoResult::not_supported);
  canfd_frame raw{};
  EXPECT_LT(bus_reads(raw), 0);  // nothing reached the bus
}

TEST_F(SocketCanSeam, RefusesInvalidFramesWithoutSending)
{
  SocketCanPort port(port_fd(), {});
  CanFrame f;
  f.id = 0x800;  // 12 bits in a standard id
  EXPECT_EQ(port.send(f), CanIoResult::error);
  EXPECT_EQ(port.counters().last_errno, EINVAL);
  canfd_frame raw{};
  EXPECT_LT(bus_reads(raw), 0);
}

TEST_F(SocketCanSeam, SkipsAndCountsRecordsThatAreNotCanFrames)
{
  SocketCanPort port(port_fd(), {});
  const std::uint8_t junk[5]{1, 2, 3, 4, 5};
  bus_writes(junk, sizeof(junk));
  canfd_frame fd_record{};  // FD record on a classic port: the kernel never does this
  bus_writes(fd_record);
  can_frame too_long{};
  too_long.can_id = 0x100;
  too_long.len = 9;
  bus_writes(too_long);
  can_frame good{};
  good.can_id = 0x701;
  good.len = 1;
  bus_writes(good);
  CanFrame received;
  ASSERT_EQ(port.receive(received), CanIoResult::ok);
  EXPECT_EQ(received.id, 0x701U);
  EXPECT_EQ(port.counters().rx_malformed, 3U);
}

TEST_F(SocketCanSeam, BusOffErrorFrameSetsBusOffAndBlocksSending)
{
  SocketCanPort port(port_fd(), {});
  bus_writes(error_frame(CAN_ERR_BUSOFF));
  CanFrame received;
  EXPECT_EQ(port.receive(received), CanIoResult::would_block);  // error frames are not returned
  EXPECT_EQ(port.status().state, CanBusState::bus_off);
  EXPECT_EQ(port.status().error_frames, 1U);
  CanFrame f;
  f.id = 0x201;
  EXPECT_EQ(port.send(f), CanIoResult::bus_off);

  bus_writes(error_frame(CAN_ERR_RESTARTED));
  EXPECT_EQ(port.receive(received), CanIoResult::would_block);
  EXPECT_EQ(port.status().state, CanBusState::error_active);
  EXPECT_EQ(port.send(f), CanIoResult::ok);
}

TEST_F(SocketCanSeam, AFrameReceivedAfterBusOffEndsBusOff)
{
  SocketCanPort port(port_fd(), {});
  bus_writes(error_frame(CAN_ERR_BUSOFF));
  can_frame f{};
  f.can_id = 0x181;
  bus_writes(f);
  CanFrame received;
  ASSERT_EQ(port.receive(received), CanIoResult::ok);
  EXPECT_EQ(port.status().state, CanBusState::error_active);
}

TEST_F(SocketCanSeam, ControllerErrorFramesSetWarningPassiveAndCounters)
{
  SocketCanPort port(port_fd(), {});
  CanFrame received;
  bus_writes(error_frame(CAN_ERR_CRTL | CAN_ERR_CNT, CAN_ERR_CRTL_TX_WARNING, 97, 3));
  EXPECT_EQ(port.receive(received), CanIoResult::would_block);
  EXPECT_EQ(port.status().state, CanBusState::error_warning);
  EXPECT_EQ(port.status().tx_error_counter, 97);
  EXPECT_EQ(port.status().rx_error_counter, 3);

  bus_writes(error_frame(CAN_ERR_CRTL | CAN_ERR_CNT, CAN_ERR_CRTL_RX_PASSIVE, 97, 128));
  EXPECT_EQ(port.receive(received), CanIoResult::would_block);
  EXPECT_EQ(port.status().state, CanBusState::error_passive);
  EXPECT_EQ(port.status().rx_error_counter, 128);

  bus_writes(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_ACTIVE));
  EXPECT_EQ(port.receive(received), CanIoResult::would_block);
  EXPECT_EQ(port.status().state, CanBusState::error_active);
  EXPECT_EQ(port.status().error_frames, 3U);
}

TEST_F(SocketCanSeam, ControllerOverflowErrorFramesAreCounted)
{
  SocketCanPort port(port_fd(), {});
  CanFrame received;
  bus_writes(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_OVERFLOW));
  bus_writes(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_OVERFLOW));
  EXPECT_EQ(port.receive(received), CanIoResult::would_block);
  EXPECT_EQ(port.status().rx_overflows, 2U);
  EXPECT_EQ(port.status().tx_overflows, 1U);
  EXPECT_EQ(port.status().state, CanBusState::error_active);
}

TEST_F(SocketCanSeam, DeliversErrorFramesWhenAskedAndStillDecodesThem)
{
  SocketCanPort port(port_fd(), {.deliver_error_frames = true});
  bus_writes(error_frame(CAN_ERR_BUSOFF));
  CanFrame received;
  ASSERT_EQ(port.receive(received), CanIoResult::ok);
  EXPECT_TRUE(received.error);
  EXPECT_EQ(received.id, CAN_ERR_BUSOFF);
  EXPECT_EQ(received.length, CAN_ERR_DLC);
  EXPECT_EQ(port.status().state, CanBusState::bus_off);
  EXPECT_EQ(port.status().rx_frames, 0U);  // an error report is not a frame from the bus
}

TEST_F(SocketCanSeam, AFrameBehindErrorFramesIsReceivedInTheSameCall)
{
  SocketCanPort port(port_fd(), {});
  bus_writes(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_WARNING));
  can_frame f{};
  f.can_id = 0x281;
  bus_writes(f);
  CanFrame received;
  ASSERT_EQ(port.receive(received), CanIoResult::ok);
  EXPECT_EQ(received.id, 0x281U);
  EXPECT_EQ(port.status().state, CanBusState::error_warning);
}

// One receive() reads at most 64 records; a burst of error reports longer than that must not
// read as an empty queue (would_block), or the data frames behind it wait for the next cycle.
TEST_F(SocketCanSeam, AFrameBehindMoreErrorFramesThanOneCallReadsIsNotHidden)
{
  SocketCanPort port(port_fd(), {});
  constexpr int kErrorFrames = 100;
  for (int i = 0; i < kErrorFrames; ++i) {
    bus_writes(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_WARNING));
  }
  can_frame f{};
  f.can_id = 0x181;
  bus_writes(f);
  CanFrame received;
  EXPECT_EQ(port.receive(received), CanIoResult::skipped);  // 64 error reports
  ASSERT_EQ(port.receive(received), CanIoResult::ok);       // 36 more, then the frame
  EXPECT_EQ(received.id, 0x181U);
  EXPECT_EQ(port.status().error_frames, static_cast<std::uint32_t>(kErrorFrames));
  EXPECT_EQ(port.receive(received), CanIoResult::would_block);
}

TEST_F(SocketCanSeam, CountsEagainWhenTheTransmitQueueIsFullAndRecovers)
{
  SocketCanPort port(port_fd(), {});
  CanFrame f;
  f.id = 0x201;
  f.length = 8;
  // Nobody reads the bus end, so the socketpair fills after a bounded number of records.
  int sent = 0;
  CanIoResult result = CanIoResult::ok;
  while (sent < 100000 && (result = port.send(f)) == CanIoResult::ok) {
    ++sent;
  }
  ASSERT_EQ(result, CanIoResult::would_block);
  EXPECT_GT(sent, 0);
  EXPECT_EQ(port.send(f), CanIoResult::would_block);
  EXPECT_EQ(port.status().tx_would_block, 2U);
  EXPECT_EQ(port.counters().tx_eagain, 2U);
  EXPECT_EQ(port.status().tx_frames, static_cast<std::uint32_t>(sent));

  canfd_frame raw{};
  ASSERT_EQ(bus_reads(raw), static_cast<ssize_t>(CAN_MTU));  // the bus drains one record
  EXPECT_EQ(port.send(f), CanIoResult::ok);
}

TEST_F(SocketCanSeam, APeerThatHungUpGivesErrorsNotSignals)
{
  SocketCanPort port(port_fd(), {});
  close_bus_end();
  CanFrame f;
  f.id = 0x201;
  EXPECT_EQ(port.send(f), CanIoResult::error);  // EPIPE without SIGPIPE (MSG_NOSIGNAL)
  EXPECT_EQ(port.counters().last_errno, EPIPE);
  CanFrame received;
  // A SEQPACKET peer hang-up reads as a 0-byte record.
  EXPECT_EQ(port.receive(received), CanIoResult::error);
  EXPECT_EQ(port.counters().last_errno, ECONNRESET);
}

SocketCanConfig config_for(const char* interface)
{
  SocketCanConfig config;
  config.interface = interface;
  return config;
}

TEST(SocketCanPort, AClosedPortReturnsErrors)
{
  SocketCanPort port;
  EXPECT_FALSE(port.is_open());
  CanFrame f;
  EXPECT_EQ(port.send(f), CanIoResult::error);
  EXPECT_EQ(port.receive(f), CanIoResult::error);
  EXPECT_EQ(port.counters().last_errno, EBADF);
}

TEST(SocketCanPort, RejectsAnInterfaceNameLongerThanIfnamsiz)
{
  SocketCanPort port;
  const SocketCanOpenResult result = port.open(config_for("a_sixteen_chars_"));
  EXPECT_EQ(result.status, SocketCanOpenStatus::invalid_interface_name);
  EXPECT_NE(result.message.find("1 to 15 characters"), std::string::npos) << result.message;
}

bool kernel_has_can()
{
  const int s = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (s < 0) {
    return false;
  }
  ::close(s);
  return true;
}

TEST(SocketCanPort, OpeningWithoutKernelCanSupportSaysWhatToDo)
{
  if (kernel_has_can()) {
    GTEST_SKIP() << "this kernel has SocketCAN; the no-kernel-support message cannot be provoked here";
  }
  SocketCanPort port;
  const SocketCanOpenResult result = port.open(config_for("vcan0"));
  EXPECT_EQ(result.status, SocketCanOpenStatus::no_kernel_can_support);
  EXPECT_FALSE(port.is_open());
  EXPECT_NE(result.message.find("vcan0"), std::string::npos) << result.message;
  EXPECT_NE(result.message.find("EAFNOSUPPORT"), std::string::npos) << result.message;
  EXPECT_NE(result.message.find("no SocketCAN support"), std::string::npos) << result.message;
  EXPECT_NE(result.message.find("modprobe can_raw vcan"), std::string::npos) << result.message;
  EXPECT_NE(result.message.find("ip link add dev vcan0 type vcan"), std::string::npos) << result.message;
}

TEST(SocketCanPort, OpeningAMissingInterfaceOnACanKernelNamesIt)
{
  if (!kernel_has_can()) {
    GTEST_SKIP() << "this kernel has no SocketCAN (socket(PF_CAN) fails); see OpeningWithoutKernelCanSupportSaysWhatToDo";
  }
  SocketCanPort port;
  const SocketCanOpenResult result = port.open(config_for("pkcnosuchcan9"));
  EXPECT_EQ(result.status, SocketCanOpenStatus::no_such_interface);
  EXPECT_NE(result.message.find("pkcnosuchcan9"), std::string::npos) << result.message;
}

}  // namespace
}  // namespace pkc::hal
