// libFuzzer target: every CANopen frame decoder (NMT, heartbeat, SDO both sides, EMCY, TPDO in
// both layouts, statusword) on arbitrary frames, then the master's receive path on the same
// frames. Decoders must never read past the frame or crash; a decoded SDO value must fit its size.

#include "hal/canopen/cia402_master.hpp"
#include "hal/canopen/cia402_state.hpp"
#include "hal/canopen/emcy.hpp"
#include "hal/canopen/nmt.hpp"
#include "hal/canopen/panda_network.hpp"
#include "hal/canopen/pdo_layout.hpp"
#include "hal/canopen/sdo.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

namespace {

using namespace pkc::hal;
using namespace pkc::hal::canopen;

// Frames from the fuzzer's bytes: [flags, id hi, id lo, length, data...] repeated.
class FuzzPort final : public CanPort {
public:
  FuzzPort(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  CanIoResult send(const CanFrame&) override { return CanIoResult::ok; }
  CanIoResult receive(CanFrame& frame) override { return next(frame) ? CanIoResult::ok : CanIoResult::would_block; }
  [[nodiscard]] CanPortStatus status() const override { return {}; }
  [[nodiscard]] bool supports_fd() const override { return true; }

  bool next(CanFrame& frame)
  {
    if (at_ + 4 > size_) {
      return false;
    }
    frame = CanFrame{};
    const std::uint8_t flags = data_[at_];
    frame.extended = (flags & 1) != 0;
    frame.remote = (flags & 2) != 0;
    frame.fd = (flags & 4) != 0;
    frame.bitrate_switch = (flags & 8) != 0;
    frame.id = (static_cast<std::uint32_t>(data_[at_ + 1]) << 8 | data_[at_ + 2]) & 0x7FFu;
    frame.length = static_cast<std::uint8_t>(data_[at_ + 3] % (CanFrame::kFdMaxLength + 1));
    at_ += 4;
    for (std::uint8_t i = 0; i < frame.length && at_ < size_; ++i) {
      frame.data[i] = data_[at_++];
    }
    return true;
  }

private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t at_ = 0;
};

void decode_all(const CanFrame& frame)
{
  NmtCommand command{};
  NmtState state{};
  std::uint8_t node = 0;
  decode_nmt(frame, command, node);
  decode_heartbeat(frame, node, state);
  Emergency emergency;
  decode_emcy(frame, node, emergency);
  const auto target = static_cast<std::uint8_t>(frame.id & 0x7Fu);
  SdoMessage message;
  if (decode_sdo_response(frame, target, message) && message.kind == SdoKind::upload && message.size != 0 &&
      message.size < 4 && (message.value >> (8 * message.size)) != 0) {
    std::abort();  // bytes outside the indicated size leaked into the value
  }
  decode_sdo_request(frame, target, message);
  TpdoData tpdo;
  std::uint8_t parts = 0;
  decode_tpdo(PdoLayout::classic, target, frame, tpdo, parts);
  decode_tpdo(PdoLayout::fd, target, frame, tpdo, parts);
  decode_statusword(static_cast<std::uint16_t>(frame.data[0] | frame.data[1] << 8));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  FuzzPort frames(data, size);
  CanFrame frame;
  while (frames.next(frame)) {
    decode_all(frame);
  }
  FuzzPort bus0(data, size);
  FuzzPort bus1(data, size);
  std::array<CanPort*, 2> ports = {&bus0, &bus1};
  std::array<DriveChannel, kPandaJoints> drives{};
  for (std::size_t i = 0; i < kPandaJoints; ++i) {
    drives[i].config = kPandaDrives[i];
  }
  Cia402Master master(kPandaBuses, ports, drives, kPandaTiming);
  master.begin(0);
  master.request(JointRequest::enable);
  for (std::int64_t t = 0; t < 5'000'000; t += 1'000'000) {
    master.receive(t);
    master.transmit(t);
  }
  return 0;
}
