#include "hal/sim/virtual_can_bus.hpp"

#include <algorithm>

namespace pkc::hal::sim {

std::uint64_t arbitration_key(const CanFrame& frame)
{
  // Standard: ID(11) RTR/RRS IDE=0.  Extended: ID(11) SRR=1 IDE=1 ID(18) RTR/RRS.
  const std::uint64_t rtr = frame.remote && !frame.fd ? 1 : 0;
  if (!frame.extended) {
    return (static_cast<std::uint64_t>(frame.id & 0x7FFu) << 21) | (rtr << 20);
  }
  const std::uint64_t base = (frame.id >> 18) & 0x7FFu;
  const std::uint64_t extension = frame.id & 0x3FFFFu;
  return (base << 21) | (1ull << 20) | (1ull << 19) | (extension << 1) | rtr;
}

CanIoResult VirtualCanEndpoint::send(const CanFrame& frame)
{
  if (status_.state == CanBusState::bus_off) {
    return CanIoResult::bus_off;
  }
  if (frame.fd && !supports_fd()) {
    return CanIoResult::not_supported;
  }
  if (tx_.full()) {
    ++status_.tx_would_block;
    return CanIoResult::would_block;
  }
  CanFrame queued = frame;
  queued.timestamp_ns = bus_.now();
  tx_.push_back(queued);
  return CanIoResult::ok;
}

CanIoResult VirtualCanEndpoint::receive(CanFrame& frame)
{
  if (rx_.empty()) {
    return CanIoResult::would_block;
  }
  frame = rx_.front();
  rx_.pop_front();
  ++status_.rx_frames;
  return CanIoResult::ok;
}

bool VirtualCanEndpoint::supports_fd() const { return bus_.bitrate().fd(); }

VirtualCanEndpoint& VirtualCanBus::add_endpoint()
{
  endpoints_.push_back(std::unique_ptr<VirtualCanEndpoint>(new VirtualCanEndpoint(*this, endpoints_.size())));
  return *endpoints_.back();
}

void VirtualCanBus::set_bus_off(std::size_t endpoint, bool bus_off)
{
  VirtualCanEndpoint& port = *endpoints_.at(endpoint);
  port.status_.state = bus_off ? CanBusState::bus_off : CanBusState::error_active;
  port.status_.tx_error_counter = bus_off ? 255 : 0;
  if (bus_off) {
    port.tx_.clear();
  }
}

std::optional<std::size_t> VirtualCanBus::arbitration_winner() const
{
  std::optional<std::size_t> winner;
  std::uint64_t best = 0;
  for (const auto& endpoint : endpoints_) {
    if (endpoint->tx_.empty()) {
      continue;
    }
    const std::uint64_t key = arbitration_key(endpoint->tx_.front());
    // Equal keys (two nodes with one COB-ID, forbidden in CANopen): lowest endpoint index wins.
    if (!winner || key < best) {
      winner = endpoint->index_;
      best = key;
    }
  }
  return winner;
}

void VirtualCanBus::start_next(std::int64_t at_ns)
{
  const std::optional<std::size_t> winner = arbitration_winner();
  if (!winner) {
    return;
  }
  VirtualCanEndpoint& sender = *endpoints_[*winner];
  InFlight flight;
  flight.frame = sender.tx_.front();
  sender.tx_.pop_front();
  flight.sender = *winner;
  const std::int64_t duration =
      canopen::frame_duration_ns(canopen::frame_bits(flight.frame, canopen::Stuffing::exact), bitrate_);
  flight.end_ns = at_ns + duration;
  statistics_.busy_ns += duration;
  in_flight_ = flight;
}

void VirtualCanBus::deliver(const Delivery& delivery)
{
  for (const auto& endpoint : endpoints_) {
    if (endpoint->index_ == delivery.sender) {
      continue;
    }
    if (endpoint->rx_.full()) {
      ++endpoint->status_.rx_overflows;
      continue;
    }
    CanFrame frame = delivery.frame;
    frame.timestamp_ns = delivery.at_ns;
    endpoint->rx_.push_back(frame);
  }
}

void VirtualCanBus::finish_in_flight()
{
  const InFlight flight = *in_flight_;
  in_flight_.reset();
  idle_since_ns_ = flight.end_ns;
  ++statistics_.frames;
  ++endpoints_[flight.sender]->status_.tx_frames;
  for (ActiveFault& active : faults_) {
    if (active.fault.id != flight.frame.id) {
      continue;
    }
    const std::uint32_t occurrence = active.seen++;
    if (occurrence < active.fault.skip || occurrence >= active.fault.skip + active.fault.count) {
      continue;
    }
    if (active.fault.action == FrameFaultAction::drop) {
      ++statistics_.dropped;
      return;
    }
    ++statistics_.delayed;
    delayed_.push_back(Delivery{flight.frame, flight.sender, flight.end_ns + active.fault.delay_ns});
    return;
  }
  deliver(Delivery{flight.frame, flight.sender, flight.end_ns});
}

void VirtualCanBus::advance_to(std::int64_t t_ns)
{
  while (true) {
    if (!in_flight_) {
      // Frames queued while the bus was busy or idle start at the later of the two times.
      std::int64_t earliest_queued = INT64_MAX;
      for (const auto& endpoint : endpoints_) {
        if (!endpoint->tx_.empty()) {
          earliest_queued = std::min(earliest_queued, endpoint->tx_.front().timestamp_ns);
        }
      }
      if (earliest_queued != INT64_MAX) {
        const std::int64_t start = std::max(idle_since_ns_, earliest_queued);
        if (start <= t_ns) {
          start_next(start);
        }
      }
    }
    std::int64_t next_delayed = INT64_MAX;
    for (const Delivery& delivery : delayed_) {
      next_delayed = std::min(next_delayed, delivery.at_ns);
    }
    const std::int64_t next_end = in_flight_ ? in_flight_->end_ns : INT64_MAX;
    if (std::min(next_delayed, next_end) > t_ns) {
      break;
    }
    if (next_delayed < next_end) {
      const auto it = std::find_if(delayed_.begin(), delayed_.end(),
                                   [next_delayed](const Delivery& d) { return d.at_ns == next_delayed; });
      const Delivery delivery = *it;
      delayed_.erase(it);
      deliver(delivery);
    } else {
      finish_in_flight();
    }
  }
  now_ = std::max(now_, t_ns);
}

std::optional<std::int64_t> VirtualCanBus::next_event_ns() const
{
  std::int64_t next = INT64_MAX;
  for (const Delivery& delivery : delayed_) {
    next = std::min(next, delivery.at_ns);
  }
  if (in_flight_) {
    next = std::min(next, in_flight_->end_ns);
  } else if (const std::optional<std::size_t> winner = arbitration_winner()) {
    const CanFrame& frame = endpoints_[*winner]->tx_.front();
    std::int64_t earliest_queued = INT64_MAX;
    for (const auto& endpoint : endpoints_) {
      if (!endpoint->tx_.empty()) {
        earliest_queued = std::min(earliest_queued, endpoint->tx_.front().timestamp_ns);
      }
    }
    const std::int64_t start = std::max({idle_since_ns_, earliest_queued, now_});
    next = std::min(next, start + canopen::frame_duration_ns(canopen::frame_bits(frame, canopen::Stuffing::exact),
                                                             bitrate_));
  }
  if (next == INT64_MAX) {
    return std::nullopt;
  }
  return next;
}

}  // namespace pkc::hal::sim
