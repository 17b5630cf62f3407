#pragma once
// A virtual CAN bus under a virtual clock, with the bus's real timing: each frame occupies the
// bus for its exact length at the configured bitrate(s) (exact stuff bits of its actual bit
// stream, CAN FD data phase at the data bitrate; hal/canopen/can_frame_bits.hpp), and when
// several endpoints have a frame pending the lowest arbitration field wins (dominant 0 wins bit
// by bit: identifier, then RTR/RRS, IDE; a standard frame beats an extended one with the same
// base id). Each endpoint is a CanPort with a FIFO transmit queue whose head takes part in
// arbitration, as a SocketCAN socket or a single-mailbox controller does.
//
// Time only moves when the caller calls advance_to(); a frame is delivered to every other
// endpoint at the end of its transmission (timestamp = end of frame, including the 3-bit
// intermission). Fault injection: drop or delay matching frames, bus-off of an endpoint.
// Host simulation code: uses the standard library's containers.

#include "hal/can/can_port.hpp"
#include "hal/canopen/can_frame_bits.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

namespace pkc::hal::sim {

class VirtualCanBus;

// Fixed-capacity FIFO, so sending and receiving on a virtual port never allocates (the master's
// servo tick is checked for allocations while it talks to these ports).
template <std::size_t Capacity>
class FrameQueue {
public:
  [[nodiscard]] bool empty() const { return size_ == 0; }
  [[nodiscard]] bool full() const { return size_ == Capacity; }
  [[nodiscard]] std::size_t size() const { return size_; }
  [[nodiscard]] const CanFrame& front() const { return frames_[head_]; }
  void push_back(const CanFrame& frame)
  {
    frames_[(head_ + size_) % Capacity] = frame;
    ++size_;
  }
  void pop_front()
  {
    head_ = (head_ + 1) % Capacity;
    --size_;
  }
  void clear() { head_ = size_ = 0; }

private:
  std::array<CanFrame, Capacity> frames_{};
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

inline constexpr std::size_t kTxQueueCapacity = 64;
inline constexpr std::size_t kRxQueueCapacity = 512;

class VirtualCanEndpoint final : public CanPort {
public:
  CanIoResult send(const CanFrame& frame) override;
  CanIoResult receive(CanFrame& frame) override;
  [[nodiscard]] CanPortStatus status() const override { return status_; }
  [[nodiscard]] bool supports_fd() const override;

  [[nodiscard]] std::size_t index() const { return index_; }
  [[nodiscard]] std::size_t pending_tx() const { return tx_.size(); }

private:
  friend class VirtualCanBus;
  VirtualCanEndpoint(VirtualCanBus& bus, std::size_t index) : bus_(bus), index_(index) {}

  VirtualCanBus& bus_;
  std::size_t index_;
  FrameQueue<kTxQueueCapacity> tx_;
  FrameQueue<kRxQueueCapacity> rx_;
  CanPortStatus status_;
};

enum class FrameFaultAction : std::uint8_t { drop, delay };

// Acts on frames with this id: lets `skip` of them pass, then acts on the next `count`.
struct FrameFault {
  std::uint32_t id = 0;
  std::uint32_t skip = 0;
  std::uint32_t count = 1;
  FrameFaultAction action = FrameFaultAction::drop;
  std::int64_t delay_ns = 0;  // action == delay: delivered this much after the frame ended
};

struct BusStatistics {
  std::uint64_t frames = 0;
  std::int64_t busy_ns = 0;
  std::uint64_t dropped = 0;
  std::uint64_t delayed = 0;
};

class VirtualCanBus {
public:
  explicit VirtualCanBus(canopen::BusBitrate bitrate) : bitrate_(bitrate) {}
  VirtualCanBus(const VirtualCanBus&) = delete;
  VirtualCanBus& operator=(const VirtualCanBus&) = delete;

  VirtualCanEndpoint& add_endpoint();

  // Runs arbitration, transmissions and deliveries up to t_ns (>= now()).
  void advance_to(std::int64_t t_ns);
  [[nodiscard]] std::int64_t now() const { return now_; }
  // Time of the next delivery (end of the frame on the bus, or a delayed frame), if any is due.
  [[nodiscard]] std::optional<std::int64_t> next_event_ns() const;

  void inject(const FrameFault& fault) { faults_.push_back(ActiveFault{fault, 0}); }
  // Bus-off: the endpoint's queue is flushed and sends fail until recovered.
  void set_bus_off(std::size_t endpoint, bool bus_off);

  [[nodiscard]] const canopen::BusBitrate& bitrate() const { return bitrate_; }
  [[nodiscard]] const BusStatistics& statistics() const { return statistics_; }

private:
  friend class VirtualCanEndpoint;

  struct InFlight {
    CanFrame frame;
    std::size_t sender = 0;
    std::int64_t end_ns = 0;
  };
  struct Delivery {
    CanFrame frame;
    std::size_t sender = 0;
    std::int64_t at_ns = 0;
  };
  struct ActiveFault {
    FrameFault fault;
    std::uint32_t seen = 0;
  };

  // The endpoint whose head frame wins arbitration, if any frame is pending.
  [[nodiscard]] std::optional<std::size_t> arbitration_winner() const;
  void start_next(std::int64_t at_ns);
  void finish_in_flight();
  void deliver(const Delivery& delivery);

  canopen::BusBitrate bitrate_;
  std::vector<std::unique_ptr<VirtualCanEndpoint>> endpoints_;
  std::optional<InFlight> in_flight_;
  std::int64_t idle_since_ns_ = 0;
  std::vector<Delivery> delayed_;
  std::vector<ActiveFault> faults_;
  std::int64_t now_ = 0;
  BusStatistics statistics_;
};

// Arbitration field as an integer: lower value wins (ISO 11898-1 §10.4.2.2 field order).
std::uint64_t arbitration_key(const CanFrame& frame);

}  // namespace pkc::hal::sim
