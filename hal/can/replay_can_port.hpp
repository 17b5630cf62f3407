#pragma once
// Plays one interface of a recorded candump log back as a CanPort under a caller-driven clock:
// receive() delivers the log's received frames once the clock reaches their (shifted) time, and
// send() checks each frame against the log's sent frames, keeping the first difference.

#include "hal/can/can_clock.hpp"
#include "hal/can/can_port.hpp"
#include "hal/can/candump_log.hpp"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

namespace pkc::hal {

struct ReplayConfig {
  // The log interface this port plays: maps e.g. the log's "can1" onto this port, whatever the
  // port is called now. Records of other interfaces are skipped.
  std::string log_interface = "can0";
  // Log time that corresponds to clock time zero; first_timestamp_ns(log) starts the replay at
  // the log's first record. One value for all ports of a log keeps their buses in step.
  std::int64_t log_time_at_clock_zero_ns = 0;
  // Error frames always update status(); when true they are also returned by receive().
  bool deliver_error_frames = false;
  bool supports_fd = true;
};

// A sent frame that differs from the log, or a send the log has no frame for.
struct ReplayMismatch {
  std::size_t sent_index = 0;           // 0-based count of frames sent on this port before it
  std::optional<CandumpRecord> expected;  // the log's frame; empty when the log had no more
  CanFrame actual;
};

class ReplayCanPort final : public CanPort {
public:
  // log and the clock's target must outlive the port. A record counts as received by the
  // recorded program unless its direction is tx (plain candump logs carry no direction).
  ReplayCanPort(std::span<const CandumpRecord> log, ReplayConfig config, CanClock clock);

  // Returns bus_off while a replayed error frame has the bus off, as the recorded port did.
  CanIoResult send(const CanFrame& frame) override;
  // Frames come in log order; frame.timestamp_ns is the record's time on the clock.
  CanIoResult receive(CanFrame& frame) override;
  [[nodiscard]] CanPortStatus status() const override { return status_; }
  [[nodiscard]] bool supports_fd() const override { return config_.supports_fd; }

  [[nodiscard]] const std::optional<ReplayMismatch>& first_mismatch() const { return first_mismatch_; }
  [[nodiscard]] bool all_received() const;       // every rx record of the interface delivered
  [[nodiscard]] std::size_t unsent_expected() const;  // tx records the program has not sent (yet)

private:
  [[nodiscard]] bool is_rx(const CandumpRecord& record) const;
  [[nodiscard]] bool is_tx(const CandumpRecord& record) const;
  void skip_to_next_rx();
  void skip_to_next_tx();

  std::span<const CandumpRecord> log_;
  ReplayConfig config_;
  CanClock clock_;
  CanPortStatus status_;
  std::size_t rx_cursor_ = 0;
  std::size_t tx_cursor_ = 0;
  std::size_t sent_ = 0;
  std::optional<ReplayMismatch> first_mismatch_;
};

// The earliest timestamp in the log (0 for an empty log), for ReplayConfig::log_time_at_clock_zero_ns.
[[nodiscard]] std::int64_t first_timestamp_ns(std::span<const CandumpRecord> log);

}  // namespace pkc::hal
