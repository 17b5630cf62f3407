#include "hal/canopen/emcy.hpp"

#include "hal/canopen/cob_id.hpp"

namespace pkc::hal::canopen {

CanFrame encode_emcy(std::uint8_t node, const Emergency& emergency)
{
  CanFrame frame;
  frame.id = emcy_cob_id(node);
  frame.length = 8;
  frame.data[0] = static_cast<std::uint8_t>(emergency.error_code & 0xFFu);
  frame.data[1] = static_cast<std::uint8_t>(emergency.error_code >> 8);
  frame.data[2] = emergency.error_register;
  for (std::size_t i = 0; i < emergency.manufacturer.size(); ++i) {
    frame.data[3 + i] = emergency.manufacturer[i];
  }
  return frame;
}

bool decode_emcy(const CanFrame& frame, std::uint8_t& node, Emergency& emergency)
{
  if (frame.extended || frame.remote || frame.error || frame.fd || frame.length != 8 || frame.id <= 0x080u ||
      frame.id > 0x080u + kMaxNodeId) {
    return false;
  }
  node = static_cast<std::uint8_t>(frame.id - 0x080u);
  emergency.error_code = static_cast<std::uint16_t>(frame.data[0] | (frame.data[1] << 8));
  emergency.error_register = frame.data[2];
  for (std::size_t i = 0; i < emergency.manufacturer.size(); ++i) {
    emergency.manufacturer[i] = frame.data[3 + i];
  }
  return true;
}

}  // namespace pkc::hal::canopen
