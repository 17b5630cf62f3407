#include "hal/can/replay_can_port.hpp"

#include "hal/can/can_error_frame.hpp"

#include <algorithm>
#include <utility>

namespace pkc::hal {

ReplayCanPort::ReplayCanPort(std::span<const CandumpRecord> log, ReplayConfig config, CanClock clock)
    : log_(log), config_(std::move(config)), clock_(std::move(clock))
{
  skip_to_next_rx();
  skip_to_next_tx();
}

bool ReplayCanPort::is_rx(const CandumpRecord& record) const
{
  return record.direction != CanDirection::tx && record.interface == config_.log_interface;
}

bool ReplayCanPort::is_tx(const CandumpRecord& record) const
{
  return record.direction == CanDirection::tx && record.interface == config_.log_interface;
}

void ReplayCanPort::skip_to_next_rx()
{
  while (rx_cursor_ < log_.size() && !is_rx(log_[rx_cursor_])) {
    ++rx_cursor_;
  }
}

void ReplayCanPort::skip_to_next_tx()
{
  while (tx_cursor_ < log_.size() && !is_tx(log_[tx_cursor_])) {
    ++tx_cursor_;
  }
}

CanIoResult ReplayCanPort::send(const CanFrame& frame)
{
  if (frame.fd && !config_.supports_fd) {
    return CanIoResult::not_supported;
  }
  // The recorded program could not send while the bus was off, so neither can this one.
  if (status_.state == CanBusState::bus_off) {
    return CanIoResult::bus_off;
  }
  if (!first_mismatch_) {
    if (tx_cursor_ >= log_.size()) {
      first_mismatch_ = ReplayMismatch{sent_, std::nullopt, frame};
    } else if (!(log_[tx_cursor_].frame == frame)) {
      first_mismatch_ = ReplayMismatch{sent_, log_[tx_cursor_], frame};
    }
  }
  if (tx_cursor_ < log_.size()) {
    ++tx_cursor_;
    skip_to_next_tx();
  }
  ++sent_;
  ++status_.tx_frames;
  return CanIoResult::ok;
}

CanIoResult ReplayCanPort::receive(CanFrame& frame)
{
  const std::int64_t now_ns = clock_();
  while (rx_cursor_ < log_.size()) {
    const CandumpRecord& record = log_[rx_cursor_];
    const std::int64_t due_ns = record.timestamp_ns - config_.log_time_at_clock_zero_ns;
    if (due_ns > now_ns) {
      return CanIoResult::would_block;
    }
    ++rx_cursor_;
    skip_to_next_rx();
    if (record.frame.error) {
      apply_error_frame(record.frame, status_);
      if (!config_.deliver_error_frames) {
        continue;
      }
    } else {
      // As on SocketCAN: a bus-off controller receives nothing, so a received frame ends bus-off.
      if (status_.state == CanBusState::bus_off) {
        status_.state = CanBusState::error_active;
      }
      ++status_.rx_frames;
    }
    frame = record.frame;
    frame.timestamp_ns = due_ns;
    return CanIoResult::ok;
  }
  return CanIoResult::would_block;
}

bool ReplayCanPort::all_received() const { return rx_cursor_ >= log_.size(); }

std::size_t ReplayCanPort::unsent_expected() const
{
  return static_cast<std::size_t>(
      std::count_if(log_.begin() + static_cast<std::ptrdiff_t>(std::min(tx_cursor_, log_.size())), log_.end(),
                    [this](const CandumpRecord& r) { return is_tx(r); }));
}

std::int64_t first_timestamp_ns(std::span<const CandumpRecord> log)
{
  if (log.empty()) {
    return 0;
  }
  return std::min_element(log.begin(), log.end(), [](const CandumpRecord& a, const CandumpRecord& b) {
           return a.timestamp_ns < b.timestamp_ns;
         })->timestamp_ns;
}

}  // namespace pkc::hal
