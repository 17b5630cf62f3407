#include "hal/can/can_error_frame.hpp"

namespace pkc::hal {

void apply_error_frame(const CanFrame& error_frame, CanPortStatus& status)
{
  if (!error_frame.error) {
    return;
  }
  ++status.error_frames;
  const std::uint32_t error_class = error_frame.id;
  const auto& d = error_frame.data;

  if ((error_class & can_error::kController) != 0U && error_frame.length > 1) {
    const std::uint8_t problem = d[1];
    if ((problem & can_error::kControllerRxOverflow) != 0U) {
      ++status.rx_overflows;
    }
    if ((problem & can_error::kControllerTxOverflow) != 0U) {
      ++status.tx_overflows;
    }
    if ((problem & (can_error::kControllerRxPassive | can_error::kControllerTxPassive)) != 0U) {
      status.state = CanBusState::error_passive;
    } else if ((problem & (can_error::kControllerRxWarning | can_error::kControllerTxWarning)) != 0U) {
      status.state = CanBusState::error_warning;
    } else if ((problem & can_error::kControllerActive) != 0U) {
      status.state = CanBusState::error_active;
    }
  }
  if ((error_class & can_error::kProtocol) != 0U && error_frame.length > 2 &&
      (d[2] & can_error::kProtocolActive) != 0U) {
    status.state = CanBusState::error_active;
  }
  // A restart report and a bus-off report can arrive in one frame; the restart is the newer event
  // only when bus-off is not also flagged, so bus-off wins.
  if ((error_class & can_error::kRestarted) != 0U) {
    status.state = CanBusState::error_active;
  }
  if ((error_class & can_error::kBusOff) != 0U) {
    status.state = CanBusState::bus_off;
  }
  // Older kernels fill the counters without CAN_ERR_CNT; candump prints them whenever non-zero.
  if (error_frame.length >= can_error::kErrorFrameLength &&
      ((error_class & can_error::kCounters) != 0U || d[6] != 0U || d[7] != 0U)) {
    status.tx_error_counter = d[6];
    status.rx_error_counter = d[7];
  }
}

}  // namespace pkc::hal
