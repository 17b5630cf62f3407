#include "hal/can/recording_can_port.hpp"

#include <utility>

namespace pkc::hal {

RecordingCanPort::RecordingCanPort(CanPort& port, CandumpWriter& writer, std::string interface,
                                   CanClock clock, RecordedRxTime rx_time)
    : port_(port), writer_(writer), interface_(std::move(interface)), clock_(std::move(clock)),
      rx_time_(rx_time)
{
}

CanIoResult RecordingCanPort::send(const CanFrame& frame)
{
  const CanIoResult result = port_.send(frame);
  if (result == CanIoResult::ok) {
    log(clock_(), frame, CanDirection::tx);
  }
  return result;
}

CanIoResult RecordingCanPort::receive(CanFrame& frame)
{
  const CanIoResult result = port_.receive(frame);
  if (result == CanIoResult::ok) {
    log(rx_time_ == RecordedRxTime::port_timestamp ? frame.timestamp_ns : clock_(), frame, CanDirection::rx);
  }
  return result;
}

void RecordingCanPort::log(std::int64_t timestamp_ns, const CanFrame& frame, CanDirection direction)
{
  if (writer_.write(timestamp_ns, interface_, frame, direction) == CandumpWriteStatus::ok) {
    ++frames_logged_;
  } else {
    ++log_failures_;
  }
}

}  // namespace pkc::hal
