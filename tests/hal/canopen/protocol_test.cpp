// CiA 301 / CiA 402 frame codecs against hand-assembled frames from the specification's layouts.

#include "hal/canopen/cia402_state.hpp"
#include "hal/canopen/cob_id.hpp"
#include "hal/canopen/emcy.hpp"
#include "hal/canopen/nmt.hpp"
#include "hal/canopen/object_index.hpp"
#include "hal/canopen/pdo_layout.hpp"
#include "hal/canopen/sdo.hpp"
#include "hal/canopen/setup_sequence.hpp"

#include <gtest/gtest.h>

namespace pkc::hal::canopen {
namespace {

CanFrame bytes(std::uint32_t id, std::initializer_list<std::uint8_t> data)
{
  CanFrame f;
  f.id = id;
  f.length = static_cast<std::uint8_t>(data.size());
  std::size_t i = 0;
  for (const std::uint8_t b : data) {
    f.data[i++] = b;
  }
  return f;
}

TEST(Nmt, EncodesCommandAndNode)
{
  EXPECT_EQ(encode_nmt(NmtCommand::start, 5), bytes(0x000, {0x01, 0x05}));
  EXPECT_EQ(encode_nmt(NmtCommand::reset_communication, 0), bytes(0x000, {0x82, 0x00}));
  NmtCommand command = NmtCommand::start;
  std::uint8_t node = 0;
  ASSERT_TRUE(decode_nmt(bytes(0x000, {0x81, 0x07}), command, node));
  EXPECT_EQ(command, NmtCommand::reset_node);
  EXPECT_EQ(node, 7);
  EXPECT_FALSE(decode_nmt(bytes(0x000, {0x03, 0x07}), command, node));
  EXPECT_FALSE(decode_nmt(bytes(0x000, {0x01}), command, node));
}

TEST(Heartbeat, DecodesBootUpAndStates)
{
  std::uint8_t node = 0;
  NmtState state = NmtState::operational;
  ASSERT_TRUE(decode_heartbeat(bytes(0x705, {0x00}), node, state));
  EXPECT_EQ(node, 5);
  EXPECT_EQ(state, NmtState::boot_up);
  ASSERT_TRUE(decode_heartbeat(bytes(0x77F, {0x7F}), node, state));
  EXPECT_EQ(state, NmtState::pre_operational);
  EXPECT_FALSE(decode_heartbeat(bytes(0x700, {0x05}), node, state));  // node 0 does not exist
  EXPECT_FALSE(decode_heartbeat(bytes(0x705, {0x06}), node, state));
}

TEST(Sdo, ExpeditedDownloadCommandSpecifiersFollowTheSize)
{
  EXPECT_EQ(encode_sdo_download(3, 0x6060, 0, 8, 1), bytes(0x603, {0x2F, 0x60, 0x60, 0x00, 0x08, 0, 0, 0}));
  EXPECT_EQ(encode_sdo_download(3, 0x1017, 0, 10, 2), bytes(0x603, {0x2B, 0x17, 0x10, 0x00, 0x0A, 0, 0, 0}));
  EXPECT_EQ(encode_sdo_download(3, 0x1600, 1, 0x60400010, 4),
            bytes(0x603, {0x23, 0x00, 0x16, 0x01, 0x10, 0x00, 0x40, 0x60}));
  EXPECT_EQ(encode_sdo_upload_request(3, 0x6061, 0), bytes(0x603, {0x40, 0x61, 0x60, 0x00, 0, 0, 0, 0}));
}

TEST(Sdo, DecodesUploadDataAckAndAbort)
{
  SdoMessage m;
  ASSERT_TRUE(decode_sdo_response(bytes(0x583, {0x4F, 0x61, 0x60, 0x00, 0x08, 0xAA, 0xBB, 0xCC}), 3, m));
  EXPECT_EQ(m.kind, SdoKind::upload);
  EXPECT_EQ(m.size, 1);
  EXPECT_EQ(m.value, 8u);  // the bytes that hold no data are masked
  ASSERT_TRUE(decode_sdo_response(bytes(0x583, {0x60, 0x17, 0x10, 0x00, 0, 0, 0, 0}), 3, m));
  EXPECT_EQ(m.kind, SdoKind::download);
  EXPECT_EQ(m.index, 0x1017);
  ASSERT_TRUE(decode_sdo_response(bytes(0x583, {0x80, 0xC2, 0x60, 0x01, 0x00, 0x00, 0x02, 0x06}), 3, m));
  EXPECT_EQ(m.kind, SdoKind::abort);
  EXPECT_EQ(m.abort_code, sdo_abort::kObjectDoesNotExist);
  EXPECT_EQ(m.subindex, 1);
  EXPECT_FALSE(decode_sdo_response(bytes(0x584, {0x60, 0, 0, 0, 0, 0, 0, 0}), 3, m));  // other node
  EXPECT_FALSE(decode_sdo_response(bytes(0x583, {0x60, 0, 0}), 3, m));                 // short
}

TEST(Sdo, ServerSideRoundTrip)
{
  SdoMessage request;
  ASSERT_TRUE(decode_sdo_request(encode_sdo_download(9, 0x607A, 0, 0xFFFFFFFEu, 4), 9, request));
  EXPECT_EQ(request.kind, SdoKind::download);
  EXPECT_EQ(request.value, 0xFFFFFFFEu);
  EXPECT_EQ(request.size, 4);
  SdoMessage response;
  ASSERT_TRUE(decode_sdo_response(encode_sdo_upload_response(9, 0x6041, 0, 0x0237, 2), 9, response));
  EXPECT_EQ(response.value, 0x0237u);
  EXPECT_EQ(response.size, 2);
  // A segmented download initiate (e = 0) is refused by this server with "unknown command".
  ASSERT_TRUE(decode_sdo_request(bytes(0x609, {0x21, 0x00, 0x10, 0x00, 20, 0, 0, 0}), 9, request));
  EXPECT_EQ(request.kind, SdoKind::abort);
  EXPECT_EQ(request.abort_code, sdo_abort::kUnknownCommand);
}

TEST(Emcy, DecodesCodeAndErrorRegister)
{
  std::uint8_t node = 0;
  Emergency e;
  ASSERT_TRUE(decode_emcy(bytes(0x085, {0x11, 0x86, 0x01, 1, 2, 3, 4, 5}), node, e));
  EXPECT_EQ(node, 5);
  EXPECT_EQ(e.error_code, emcy_code::kFollowingError);
  EXPECT_EQ(e.error_register, 0x01);
  EXPECT_EQ(e.manufacturer[4], 5);
  EXPECT_FALSE(decode_emcy(bytes(0x080, {}), node, e));  // that is SYNC
  EXPECT_EQ(encode_emcy(5, e), bytes(0x085, {0x11, 0x86, 0x01, 1, 2, 3, 4, 5}));
}

TEST(Cia402, DecodesEveryStatuswordPattern)
{
  EXPECT_EQ(decode_statusword(0x0000), PowerState::not_ready_to_switch_on);
  EXPECT_EQ(decode_statusword(0x0250), PowerState::switch_on_disabled);  // with remote + voltage bits
  EXPECT_EQ(decode_statusword(0x0231), PowerState::ready_to_switch_on);
  EXPECT_EQ(decode_statusword(0x0233), PowerState::switched_on);
  EXPECT_EQ(decode_statusword(0x1237), PowerState::operation_enabled);
  EXPECT_EQ(decode_statusword(0x0217), PowerState::quick_stop_active);
  EXPECT_EQ(decode_statusword(0x021F), PowerState::fault_reaction_active);
  EXPECT_EQ(decode_statusword(0x0218), PowerState::fault);
  EXPECT_EQ(decode_statusword(0x0001), PowerState::unknown);
}

TEST(Cia402, ControlwordWalksToOperationEnabled)
{
  EXPECT_EQ(next_controlword(PowerState::switch_on_disabled, PowerGoal::operation_enabled, false, 0), 0x0006);
  EXPECT_EQ(next_controlword(PowerState::ready_to_switch_on, PowerGoal::operation_enabled, false, 0), 0x0007);
  EXPECT_EQ(next_controlword(PowerState::switched_on, PowerGoal::operation_enabled, false, 0), 0x000F);
  EXPECT_EQ(next_controlword(PowerState::operation_enabled, PowerGoal::operation_enabled, false, 0), 0x000F);
  EXPECT_EQ(next_controlword(PowerState::operation_enabled, PowerGoal::quick_stop, false, 0), 0x0002);
  EXPECT_EQ(next_controlword(PowerState::operation_enabled, PowerGoal::switched_off, false, 0), 0x0006);
}

TEST(Cia402, FaultResetIsARisingEdge)
{
  EXPECT_EQ(next_controlword(PowerState::fault, PowerGoal::operation_enabled, false, 0x000F), 0x0000);
  EXPECT_EQ(next_controlword(PowerState::fault, PowerGoal::operation_enabled, true, 0x0000), 0x0080);
  EXPECT_EQ(next_controlword(PowerState::fault, PowerGoal::operation_enabled, true, 0x0080), 0x0000);
}

TEST(Pdo, FdLayoutCarriesTargetsAndFeedForwardInOneFrame)
{
  const CanFrame rpdo = encode_rpdo(PdoLayout::fd, 4, RpdoData{0x000F, -2, 1000});
  EXPECT_EQ(rpdo.id, 0x204u);
  EXPECT_TRUE(rpdo.fd);
  EXPECT_TRUE(rpdo.bitrate_switch);
  EXPECT_EQ(rpdo.length, 12);
  const std::array<std::uint8_t, 10> expected = {0x0F, 0x00, 0xFE, 0xFF, 0xFF, 0xFF, 0xE8, 0x03, 0x00, 0x00};
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(rpdo.data[i], expected[i]) << i;
  }
  CanFrame tpdo = rpdo;
  tpdo.id = 0x184;
  TpdoData data;
  std::uint8_t parts = 0;
  ASSERT_TRUE(decode_tpdo(PdoLayout::fd, 4, tpdo, data, parts));
  EXPECT_EQ(parts, tpdo_part::kAll);
  EXPECT_EQ(data.statusword, 0x000F);
  EXPECT_EQ(data.position_actual, -2);
  EXPECT_EQ(data.velocity_actual, 1000);
}

TEST(Pdo, ClassicLayoutSplitsTheTpdo)
{
  TpdoData data;
  std::uint8_t parts = 0;
  ASSERT_TRUE(decode_tpdo(PdoLayout::classic, 2, bytes(0x182, {0x37, 0x02, 1, 0, 0, 0}), data, parts));
  EXPECT_EQ(parts, tpdo_part::kStatusAndPosition);
  EXPECT_EQ(data.statusword, 0x0237);
  EXPECT_EQ(data.position_actual, 1);
  ASSERT_TRUE(decode_tpdo(PdoLayout::classic, 2, bytes(0x282, {0xFF, 0xFF, 0xFF, 0xFF}), data, parts));
  EXPECT_EQ(parts, tpdo_part::kVelocity);
  EXPECT_EQ(data.velocity_actual, -1);
  EXPECT_FALSE(decode_tpdo(PdoLayout::classic, 2, bytes(0x182, {0x37, 0x02}), data, parts));
  EXPECT_EQ(encode_rpdo(PdoLayout::classic, 2, RpdoData{6, 5, 99}), bytes(0x202, {6, 0, 5, 0, 0, 0}));
}

// A SocketCAN error frame carries CAN_ERR_* class bits in its id (linux/can/error.h): CAN_ERR_CRTL
// | CAN_ERR_BUSERROR is 0x084, with CAN_ERR_CNT 0x284, always 8 bytes. Decoded as CANopen, the first
// would be node 4's EMCY and the second node 4's TPDO2.
TEST(ErrorFrames, AreNeverDecodedAsCanopenMessages)
{
  CanFrame error = bytes(0x084, {0x00, 0x04, 0x00, 0x00, 0x00, 0x00, 0x10, 0x20});
  error.error = true;
  std::uint8_t node = 0;
  Emergency e;
  EXPECT_FALSE(decode_emcy(error, node, e));
  error.id = 0x284;
  TpdoData data;
  std::uint8_t parts = 0;
  EXPECT_FALSE(decode_tpdo(PdoLayout::classic, 4, error, data, parts));
  CanFrame beat = bytes(0x704, {0x05});
  beat.error = true;
  NmtState state = NmtState::boot_up;
  EXPECT_FALSE(decode_heartbeat(beat, node, state));
  beat.error = false;
  EXPECT_TRUE(decode_heartbeat(beat, node, state));
}

TEST(SetupSequence, MapsPdosInTheCia301Order)
{
  SetupSequence steps;
  const std::size_t count = build_setup_sequence(PdoLayout::fd, 1, CycleTiming{}, steps);
  ASSERT_EQ(count, 23u);  // 5 + RPDO1 8 + RPDO2 off 1 + TPDO1 8 + TPDO2 off 1
  EXPECT_EQ(steps[0].index, od::kProducerHeartbeatTime);
  EXPECT_EQ(steps[1].index, od::kModesOfOperation);
  EXPECT_EQ(steps[1].value, 8u);
  EXPECT_TRUE(steps[2].upload);
  // RPDO1: off, sync type, count 0, three entries, count 3, on.
  EXPECT_EQ(steps[5].index, 0x1400);
  EXPECT_EQ(steps[5].value, 0x80000201u);
  EXPECT_EQ(steps[7].index, 0x1600);
  EXPECT_EQ(steps[7].value, 0u);
  EXPECT_EQ(steps[8].value, 0x60400010u);
  EXPECT_EQ(steps[11].value, 3u);
  EXPECT_EQ(steps[12].value, 0x201u);
  CycleTiming odd;
  odd.cycle_ns = 1'234'567;
  EXPECT_EQ(build_setup_sequence(PdoLayout::fd, 1, odd, steps), 0u);
}

}  // namespace
}  // namespace pkc::hal::canopen
