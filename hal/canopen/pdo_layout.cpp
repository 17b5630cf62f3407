#include "hal/canopen/pdo_layout.hpp"

#include "hal/canopen/cob_id.hpp"
#include "hal/canopen/object_index.hpp"

namespace pkc::hal::canopen {

namespace {

constexpr std::uint8_t kFdPdoFrameLength = 12;  // 10 mapped bytes in the next FD frame length

void put_u16(CanFrame& frame, std::size_t at, std::uint16_t value)
{
  frame.data[at] = static_cast<std::uint8_t>(value & 0xFFu);
  frame.data[at + 1] = static_cast<std::uint8_t>(value >> 8);
}

void put_i32(CanFrame& frame, std::size_t at, std::int32_t value)
{
  const auto bits = static_cast<std::uint32_t>(value);
  for (std::size_t i = 0; i < 4; ++i) {
    frame.data[at + i] = static_cast<std::uint8_t>(bits >> (8 * i));
  }
}

std::uint16_t get_u16(const CanFrame& frame, std::size_t at)
{
  return static_cast<std::uint16_t>(frame.data[at] | (frame.data[at + 1] << 8));
}

std::int32_t get_i32(const CanFrame& frame, std::size_t at)
{
  std::uint32_t bits = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    bits |= static_cast<std::uint32_t>(frame.data[at + i]) << (8 * i);
  }
  return static_cast<std::int32_t>(bits);
}

bool is_pdo_shaped(const CanFrame& frame, PdoLayout layout)
{
  return !frame.extended && !frame.remote && !frame.error && frame.fd == (layout == PdoLayout::fd);
}

}  // namespace

CanFrame encode_rpdo(PdoLayout layout, std::uint8_t node, const RpdoData& data)
{
  CanFrame frame;
  frame.id = rpdo_cob_id(0, node);
  put_u16(frame, 0, data.controlword);
  put_i32(frame, 2, data.target_position);
  if (layout == PdoLayout::fd) {
    put_i32(frame, 6, data.velocity_offset);
    frame.fd = true;
    frame.bitrate_switch = true;
    frame.length = kFdPdoFrameLength;
  } else {
    frame.length = 6;
  }
  return frame;
}

bool decode_tpdo(PdoLayout layout, std::uint8_t node, const CanFrame& frame, TpdoData& data, std::uint8_t& parts)
{
  if (!is_pdo_shaped(frame, layout)) {
    return false;
  }
  if (frame.id == tpdo_cob_id(0, node)) {
    const std::uint8_t needed = layout == PdoLayout::fd ? 10 : 6;
    if (frame.length < needed) {
      return false;
    }
    data.statusword = get_u16(frame, 0);
    data.position_actual = get_i32(frame, 2);
    parts = tpdo_part::kStatusAndPosition;
    if (layout == PdoLayout::fd) {
      data.velocity_actual = get_i32(frame, 6);
      parts = tpdo_part::kAll;
    }
    return true;
  }
  if (layout == PdoLayout::classic && frame.id == tpdo_cob_id(1, node) && frame.length >= 4) {
    data.velocity_actual = get_i32(frame, 0);
    parts = tpdo_part::kVelocity;
    return true;
  }
  return false;
}

std::array<PdoConfiguration, 4> pdo_configurations(PdoLayout layout, std::uint8_t node)
{
  using od::mapping_entry;
  std::array<PdoConfiguration, 4> pdos{};
  PdoConfiguration& rpdo1 = pdos[0];
  rpdo1.communication_index = od::kRpdoCommunication;
  rpdo1.mapping_index = od::kRpdoMapping;
  rpdo1.cob_id = rpdo_cob_id(0, node);
  rpdo1.entries = {mapping_entry(od::kControlword, 0, 16), mapping_entry(od::kTargetPosition, 0, 32),
                   mapping_entry(od::kVelocityOffset, 0, 32), 0};
  rpdo1.entry_count = layout == PdoLayout::fd ? 3 : 2;

  PdoConfiguration& rpdo2 = pdos[1];
  rpdo2.communication_index = od::kRpdoCommunication + 1;
  rpdo2.mapping_index = od::kRpdoMapping + 1;
  rpdo2.cob_id = rpdo_cob_id(1, node) | kPdoInvalidBit;

  // TPDOs without RTR: the master never requests one by remote frame (CiA AN 802 advises against
  // them), and drives that do not answer remote frames refuse a COB-ID that allows them. RPDOs
  // keep the reserved bit 30 at 0.
  PdoConfiguration& tpdo1 = pdos[2];
  tpdo1.communication_index = od::kTpdoCommunication;
  tpdo1.mapping_index = od::kTpdoMapping;
  tpdo1.cob_id = tpdo_cob_id(0, node) | kTpdoNoRtrBit;
  tpdo1.entries = {mapping_entry(od::kStatusword, 0, 16), mapping_entry(od::kPositionActual, 0, 32),
                   mapping_entry(od::kVelocityActual, 0, 32), 0};
  tpdo1.entry_count = layout == PdoLayout::fd ? 3 : 2;

  PdoConfiguration& tpdo2 = pdos[3];
  tpdo2.communication_index = od::kTpdoCommunication + 1;
  tpdo2.mapping_index = od::kTpdoMapping + 1;
  if (layout == PdoLayout::fd) {
    tpdo2.cob_id = tpdo_cob_id(1, node) | kTpdoNoRtrBit | kPdoInvalidBit;
  } else {
    tpdo2.cob_id = tpdo_cob_id(1, node) | kTpdoNoRtrBit;
    tpdo2.entries = {mapping_entry(od::kVelocityActual, 0, 32), 0, 0, 0};
    tpdo2.entry_count = 1;
  }
  return pdos;
}

std::uint8_t tpdos_per_cycle(PdoLayout layout) { return layout == PdoLayout::fd ? 1 : 2; }

}  // namespace pkc::hal::canopen
