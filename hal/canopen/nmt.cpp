#include "hal/canopen/nmt.hpp"

#include "hal/canopen/cob_id.hpp"

namespace pkc::hal::canopen {

namespace {

bool is_plain_standard(const CanFrame& frame)
{
  return !frame.extended && !frame.remote && !frame.fd && !frame.error;
}

}  // namespace

CanFrame encode_nmt(NmtCommand command, std::uint8_t node)
{
  CanFrame frame;
  frame.id = kNmtCobId;
  frame.length = 2;
  frame.data[0] = static_cast<std::uint8_t>(command);
  frame.data[1] = node;
  return frame;
}

bool decode_nmt(const CanFrame& frame, NmtCommand& command, std::uint8_t& node)
{
  if (!is_plain_standard(frame) || frame.id != kNmtCobId || frame.length != 2 || frame.data[1] > kMaxNodeId) {
    return false;
  }
  switch (frame.data[0]) {
  case 0x01:
  case 0x02:
  case 0x80:
  case 0x81:
  case 0x82:
    command = static_cast<NmtCommand>(frame.data[0]);
    node = frame.data[1];
    return true;
  default:
    return false;
  }
}

CanFrame encode_sync()
{
  CanFrame frame;
  frame.id = kSyncCobId;
  frame.length = 0;
  return frame;
}

bool is_sync(const CanFrame& frame)
{
  // A SYNC may carry the optional 1-byte counter (CiA 301 §7.2.5); both forms are SYNC.
  return is_plain_standard(frame) && frame.id == kSyncCobId && frame.length <= 1;
}

CanFrame encode_heartbeat(std::uint8_t node, NmtState state)
{
  CanFrame frame;
  frame.id = heartbeat_cob_id(node);
  frame.length = 1;
  frame.data[0] = static_cast<std::uint8_t>(state);
  return frame;
}

bool decode_heartbeat(const CanFrame& frame, std::uint8_t& node, NmtState& state)
{
  if (!is_plain_standard(frame) || frame.length != 1 || frame.id <= 0x700u || frame.id > 0x700u + kMaxNodeId) {
    return false;
  }
  // Bit 7 is the node-guarding toggle bit, never set in heartbeat messages; mask it as CiA 301 allows.
  const std::uint8_t value = frame.data[0] & 0x7Fu;
  switch (value) {
  case 0x00:
  case 0x04:
  case 0x05:
  case 0x7F:
    node = static_cast<std::uint8_t>(frame.id - 0x700u);
    state = static_cast<NmtState>(value);
    return true;
  default:
    return false;
  }
}

}  // namespace pkc::hal::canopen
