#pragma once
// Wraps any CanPort and writes every frame it sends (" T") and receives (" R") to a candump log,
// so a run on hardware or in simulation can be replayed (replay_can_port.hpp) and compared.

#include "hal/can/can_clock.hpp"
#include "hal/can/can_port.hpp"
#include "hal/can/candump_log.hpp"

#include <cstdint>
#include <string>

namespace pkc::hal {

// Where a received frame's log time comes from. The port's stamp is the more exact one (kernel
// receive time on SocketCAN); the clock keeps both directions on one time base when the port's
// stamps are on another clock.
enum class RecordedRxTime : std::uint8_t { port_timestamp, clock };

class RecordingCanPort final : public CanPort {
public:
  // port, writer and the clock's target must outlive the recorder. interface is the name logged.
  RecordingCanPort(CanPort& port, CandumpWriter& writer, std::string interface, CanClock clock,
                   RecordedRxTime rx_time = RecordedRxTime::port_timestamp);

  // Forwards to the port; a frame the port accepts is logged at the clock's time.
  CanIoResult send(const CanFrame& frame) override;
  CanIoResult receive(CanFrame& frame) override;
  [[nodiscard]] CanPortStatus status() const override { return port_.status(); }
  [[nodiscard]] bool supports_fd() const override { return port_.supports_fd(); }

  [[nodiscard]] std::uint32_t frames_logged() const { return frames_logged_; }
  // Frames that crossed the port but are missing from the log (stream failure, invalid frame).
  [[nodiscard]] std::uint32_t log_failures() const { return log_failures_; }

private:
  void log(std::int64_t timestamp_ns, const CanFrame& frame, CanDirection direction);

  CanPort& port_;
  CandumpWriter& writer_;
  std::string interface_;
  CanClock clock_;
  RecordedRxTime rx_time_;
  std::uint32_t frames_logged_ = 0;
  std::uint32_t log_failures_ = 0;
};

}  // namespace pkc::hal
