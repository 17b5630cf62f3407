#include "hal/can/socketcan_port.hpp"

#include "hal/can/can_clock.hpp"
#include "hal/can/can_error_frame.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

namespace pkc::hal {
namespace {

static_assert(can_error::kFlag == CAN_ERR_FLAG);
static_assert(can_error::kController == CAN_ERR_CRTL && can_error::kBusOff == CAN_ERR_BUSOFF &&
              can_error::kRestarted == CAN_ERR_RESTARTED && can_error::kProtocol == CAN_ERR_PROT &&
              can_error::kCounters == CAN_ERR_CNT);
static_assert(can_error::kControllerRxOverflow == CAN_ERR_CRTL_RX_OVERFLOW &&
              can_error::kControllerTxOverflow == CAN_ERR_CRTL_TX_OVERFLOW &&
              can_error::kControllerRxWarning == CAN_ERR_CRTL_RX_WARNING &&
              can_error::kControllerTxWarning == CAN_ERR_CRTL_TX_WARNING &&
              can_error::kControllerRxPassive == CAN_ERR_CRTL_RX_PASSIVE &&
              can_error::kControllerTxPassive == CAN_ERR_CRTL_TX_PASSIVE &&
              can_error::kControllerActive == CAN_ERR_CRTL_ACTIVE &&
              can_error::kProtocolActive == CAN_ERR_PROT_ACTIVE && can_error::kErrorFrameLength == CAN_ERR_DLC);
static_assert(CanFrame::kExtendedIdMask == CAN_EFF_MASK && CanFrame::kStandardIdMask == CAN_SFF_MASK);

// A flood of error frames must not keep one receive() call busy for ever; the caller's own
// budget decides whether to call again (CanIoResult::skipped).
constexpr int kMaxRecordsPerReceive = 64;

std::string errno_text(int error)
{
  const char* name = strerrorname_np(error);
  return std::string(std::strerror(error)) + " (" + (name != nullptr ? name : "errno " + std::to_string(error)) + ")";
}

constexpr const char* kVcanHint =
    "create a virtual bus with `sudo ip link add dev vcan0 type vcan && sudo ip link set up vcan0` "
    "(see docs/can.md)";

}  // namespace

SocketCanPort::SocketCanPort(int fd, SocketCanIoOptions io) : fd_(fd), io_(io)
{
  if (fd_ >= 0) {
    const int flags = fcntl(fd_, F_GETFL);
    if (flags >= 0) {
      fcntl(fd_, F_SETFL, flags | O_NONBLOCK);
    }
    enable_receive_metadata();
  }
}

SocketCanPort::~SocketCanPort() { close(); }

void SocketCanPort::close()
{
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
}

void SocketCanPort::enable_receive_metadata()
{
  // Without these the port still works: receive() then stamps frames in user space.
  const int on = 1;
  setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof(on));
  setsockopt(fd_, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof(on));
}

SocketCanOpenResult SocketCanPort::open(const SocketCanConfig& config)
{
  close();
  status_ = CanPortStatus{};
  counters_ = SocketCanCounters{};
  last_kernel_drop_count_ = 0;
  io_ = config.io;
  const std::string& name = config.interface;
  if (name.empty() || name.size() >= IFNAMSIZ) {
    return {SocketCanOpenStatus::invalid_interface_name,
            "CAN interface name '" + name + "' must be 1 to " + std::to_string(IFNAMSIZ - 1) + " characters"};
  }
  if (config.filters.size() > CAN_RAW_FILTER_MAX) {
    return {SocketCanOpenStatus::too_many_filters, "CAN interface " + name + ": " +
                                                       std::to_string(config.filters.size()) +
                                                       " receive filters, the kernel takes at most " +
                                                       std::to_string(CAN_RAW_FILTER_MAX)};
  }

  const int s = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (s < 0) {
    const int e = errno;
    if (e == EAFNOSUPPORT || e == EPROTONOSUPPORT) {
      return {SocketCanOpenStatus::no_kernel_can_support,
              "cannot open CAN interface " + name + ": socket(PF_CAN, SOCK_RAW, CAN_RAW) failed: " +
                  errno_text(e) +
                  ". This kernel has no SocketCAN support (CONFIG_CAN, CONFIG_CAN_RAW): load the modules with "
                  "`sudo modprobe can_raw vcan`, " +
                  kVcanHint + ", or run on a kernel built with CAN"};
    }
    const auto status = (e == EACCES || e == EPERM) ? SocketCanOpenStatus::permission_denied
                                                    : SocketCanOpenStatus::system_error;
    return {status, "cannot open CAN interface " + name + ": socket(PF_CAN, SOCK_RAW, CAN_RAW) failed: " +
                        errno_text(e)};
  }
  fd_ = s;

  const auto fail = [this, &name](SocketCanOpenStatus status, const std::string& what) {
    const int e = errno;
    close();
    return SocketCanOpenResult{status, "cannot open CAN interface " + name + ": " + what + ": " + errno_text(e)};
  };

  const unsigned int index = if_nametoindex(name.c_str());
  if (index == 0) {
    SocketCanOpenResult result = fail(SocketCanOpenStatus::no_such_interface, "no such interface");
    result.message += "; check `ip link show`, or " + std::string(kVcanHint);
    return result;
  }

  if (io_.fd) {
    ifreq request{};
    std::strncpy(request.ifr_name, name.c_str(), IFNAMSIZ - 1);
    if (ioctl(fd_, SIOCGIFMTU, &request) < 0) {
      return fail(SocketCanOpenStatus::system_error, "ioctl(SIOCGIFMTU)");
    }
    static_assert(interface_mtu_carries_fd(CANFD_MTU) && !interface_mtu_carries_fd(CAN_MTU));
    if (!interface_mtu_carries_fd(request.ifr_mtu)) {
      const int mtu = request.ifr_mtu;
      close();
      return {SocketCanOpenStatus::fd_not_supported,
              "CAN interface " + name + " is classic CAN only (MTU " + std::to_string(mtu) +
                  "; CAN FD needs 72, or a CAN XL interface's 76..2060): `sudo ip link set " + name +
                  " mtu 72` on an FD-capable controller, or open it without FD"};
    }
    const int on = 1;
    if (setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof(on)) < 0) {
      return fail(SocketCanOpenStatus::fd_not_supported, "setsockopt(CAN_RAW_FD_FRAMES)");
    }
  }

  if (!config.filters.empty()) {
    std::vector<can_filter> filters;
    filters.reserve(config.filters.size());
    for (const CanIdFilter& f : config.filters) {
      const canid_t id_mask = f.extended ? CAN_EFF_MASK : CAN_SFF_MASK;
      // CAN_EFF_FLAG in the mask makes a standard-id filter reject extended frames and vice versa.
      filters.push_back({(f.id & id_mask) | (f.extended ? CAN_EFF_FLAG : 0U), (f.mask & id_mask) | CAN_EFF_FLAG});
    }
    if (setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(),
                   static_cast<socklen_t>(filters.size() * sizeof(can_filter))) < 0) {
      return fail(SocketCanOpenStatus::system_error, "setsockopt(CAN_RAW_FILTER)");
    }
  }

  const can_err_mask_t error_mask = CAN_ERR_MASK;
  if (setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &error_mask, sizeof(error_mask)) < 0) {
    return fail(SocketCanOpenStatus::system_error, "setsockopt(CAN_RAW_ERR_FILTER)");
  }
  enable_receive_metadata();

  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = static_cast<int>(index);
  if (bind(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) < 0) {
    return fail(SocketCanOpenStatus::system_error, "bind");
  }
  return {SocketCanOpenStatus::ok, {}};
}

CanIoResult SocketCanPort::send(const CanFrame& frame)
{
  if (fd_ < 0) {
    counters_.last_errno = EBADF;
    return CanIoResult::error;
  }
  if (frame.fd && !io_.fd) {
    return CanIoResult::not_supported;
  }
  if (frame.error || !is_valid(frame)) {
    counters_.last_errno = EINVAL;
    return CanIoResult::error;
  }
  // The controller sends nothing until it restarts, which it reports with CAN_ERR_RESTARTED.
  if (status_.state == CanBusState::bus_off) {
    return CanIoResult::bus_off;
  }
  canfd_frame raw{};
  raw.can_id = frame.id | (frame.extended ? CAN_EFF_FLAG : 0U) | (frame.remote ? CAN_RTR_FLAG : 0U);
  raw.len = frame.length;
  if (frame.fd) {
    raw.flags = static_cast<std::uint8_t>((frame.bitrate_switch ? CANFD_BRS : 0U) |
                                          (frame.error_state_indicator ? CANFD_ESI : 0U));
  }
  if (!frame.remote) {
    std::memcpy(raw.data, frame.data.data(), frame.length);
  }
  if (frame.len8_dlc != 0) {
    // struct can_frame keeps the raw DLC where canfd_frame has a reserved byte; the kernel sends it
    // only with CAN_CTRLMODE_CC_LEN8_DLC set on the interface.
    can_frame classic{};
    std::memcpy(&classic, &raw, CAN_MTU);
    classic.len8_dlc = frame.len8_dlc;
    std::memcpy(&raw, &classic, CAN_MTU);
  }
  const std::size_t size = frame.fd ? CANFD_MTU : CAN_MTU;
  const ssize_t n = ::send(fd_, &raw, size, MSG_DONTWAIT | MSG_NOSIGNAL);
  if (n == static_cast<ssize_t>(size)) {
    ++status_.tx_frames;
    return CanIoResult::ok;
  }
  const int e = n < 0 ? errno : EMSGSIZE;
  if (e == EAGAIN || e == EWOULDBLOCK) {
    ++counters_.tx_eagain;
    ++status_.tx_would_block;
    return CanIoResult::would_block;
  }
  if (e == ENOBUFS) {
    ++counters_.tx_enobufs;
    ++status_.tx_would_block;
    return CanIoResult::would_block;
  }
  counters_.last_errno = e;
  return CanIoResult::error;
}

CanIoResult SocketCanPort::receive(CanFrame& frame)
{
  if (fd_ < 0) {
    counters_.last_errno = EBADF;
    return CanIoResult::error;
  }
  for (int record = 0; record < kMaxRecordsPerReceive; ++record) {
    canfd_frame raw{};
    iovec iov{&raw, sizeof(raw)};
    alignas(cmsghdr) unsigned char control[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t))];
    msghdr message{};
    message.msg_iov = &iov;
    message.msg_iovlen = 1;
    message.msg_control = control;
    message.msg_controllen = sizeof(control);
    const ssize_t n = recvmsg(fd_, &message, MSG_DONTWAIT);
    if (n < 0) {
      const int e = errno;
      if (e == EAGAIN || e == EWOULDBLOCK || e == EINTR) {
        return CanIoResult::would_block;
      }
      counters_.last_errno = e;
      return CanIoResult::error;
    }
    if (n == 0) {
      // A CAN socket never yields an empty datagram; a socketpair seam does when the peer hangs up.
      counters_.last_errno = ECONNRESET;
      return CanIoResult::error;
    }

    std::int64_t timestamp_ns = -1;
    for (cmsghdr* c = CMSG_FIRSTHDR(&message); c != nullptr; c = CMSG_NXTHDR(&message, c)) {
      if (c->cmsg_level != SOL_SOCKET) {
        continue;
      }
      if (c->cmsg_type == SCM_TIMESTAMPNS) {
        timespec ts{};
        std::memcpy(&ts, CMSG_DATA(c), sizeof(ts));
        timestamp_ns = static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
      } else if (c->cmsg_type == SO_RXQ_OVFL) {
        std::uint32_t drops = 0;
        std::memcpy(&drops, CMSG_DATA(c), sizeof(drops));
        // The kernel reports a running total that wraps at 2^32.
        const std::uint32_t new_drops = drops - last_kernel_drop_count_;
        last_kernel_drop_count_ = drops;
        counters_.kernel_drops += new_drops;
        status_.rx_overflows += new_drops;
      }
    }

    const bool classic = n == static_cast<ssize_t>(CAN_MTU);
    const bool fd = n == static_cast<ssize_t>(CANFD_MTU) && io_.fd;
    const bool truncated = (message.msg_flags & MSG_TRUNC) != 0;
    if (truncated || (!classic && !fd) || (classic && raw.len > CAN_MAX_DLEN) || (fd && !is_fd_length(raw.len))) {
      ++counters_.rx_malformed;
      continue;
    }

    frame = CanFrame{};
    frame.timestamp_ns = timestamp_ns >= 0 ? timestamp_ns : realtime_now_ns();
    frame.length = raw.len;
    std::memcpy(frame.data.data(), raw.data, raw.len);
    if (classic) {
      can_frame as_classic{};
      std::memcpy(&as_classic, &raw, CAN_MTU);
      if (as_classic.len == CAN_MAX_DLEN && as_classic.len8_dlc > CAN_MAX_DLEN && as_classic.len8_dlc <= CAN_MAX_RAW_DLC) {
        frame.len8_dlc = as_classic.len8_dlc;
      }
    }
    if ((raw.can_id & CAN_ERR_FLAG) != 0U) {
      frame.error = true;
      frame.id = raw.can_id & CAN_ERR_MASK;
      frame.length = raw.len > CAN_ERR_DLC ? static_cast<std::uint8_t>(CAN_ERR_DLC) : raw.len;
      apply_error_frame(frame, status_);
      if (!io_.deliver_error_frames) {
        continue;
      }
      return CanIoResult::ok;
    }
    frame.extended = (raw.can_id & CAN_EFF_FLAG) != 0U;
    frame.id = raw.can_id & (frame.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
    if (fd) {
      frame.fd = true;
      frame.bitrate_switch = (raw.flags & CANFD_BRS) != 0U;
      frame.error_state_indicator = (raw.flags & CANFD_ESI) != 0U;
    } else {
      frame.remote = (raw.can_id & CAN_RTR_FLAG) != 0U;
    }
    // A bus-off controller receives nothing, so a frame queued after the bus-off report proves a
    // restart even if its report was lost (e.g. the link was taken down and up by hand).
    if (status_.state == CanBusState::bus_off) {
      status_.state = CanBusState::error_active;
    }
    ++status_.rx_frames;
    return CanIoResult::ok;
  }
  // Not would_block: data frames may be queued behind the skipped records, and a caller that
  // took would_block for an empty queue would leave them for the next cycle.
  return CanIoResult::skipped;
}

}  // namespace pkc::hal
