#pragma once
// COB-IDs of the CiA 301 predefined connection set: function code + node id.
// Source: CiA 301 v4.2 §7.3.5 (Table 71), as tabulated in CANopenNode (301/CO_driver.h,
// CO_Default_CAN_ID_t) and the python canopen docs ("Network management", "PDO").

#include <cstdint>

namespace pkc::hal::canopen {

inline constexpr std::uint8_t kMaxNodeId = 127;
inline constexpr std::uint32_t kNmtCobId = 0x000;
inline constexpr std::uint32_t kSyncCobId = 0x080;
// PDO communication parameter sub 1: bit 31 set = PDO not valid (CiA 301 §7.5.2.35).
inline constexpr std::uint32_t kPdoInvalidBit = 0x80000000u;
// TPDO COB-ID bit 30 set: no RTR allowed on this PDO (reserved in an RPDO's COB-ID).
// Source: CiA 301 v4.2 object 1800h sub 1, as lely-core src/co/tpdo.c reads it (RTR only if clear).
inline constexpr std::uint32_t kTpdoNoRtrBit = 0x40000000u;

constexpr std::uint32_t emcy_cob_id(std::uint8_t node) { return 0x080u + node; }
// pdo = 0..3 selects TPDO1..TPDO4 (0x180, 0x280, 0x380, 0x480).
constexpr std::uint32_t tpdo_cob_id(std::uint8_t pdo, std::uint8_t node) { return 0x180u + 0x100u * pdo + node; }
// pdo = 0..3 selects RPDO1..RPDO4 (0x200, 0x300, 0x400, 0x500).
constexpr std::uint32_t rpdo_cob_id(std::uint8_t pdo, std::uint8_t node) { return 0x200u + 0x100u * pdo + node; }
// SDO server -> client (the drive answers on 0x580 + id).
constexpr std::uint32_t sdo_response_cob_id(std::uint8_t node) { return 0x580u + node; }
// SDO client -> server (the master asks on 0x600 + id).
constexpr std::uint32_t sdo_request_cob_id(std::uint8_t node) { return 0x600u + node; }
constexpr std::uint32_t heartbeat_cob_id(std::uint8_t node) { return 0x700u + node; }

constexpr bool is_valid_node_id(std::uint8_t node) { return node >= 1 && node <= kMaxNodeId; }

}  // namespace pkc::hal::canopen
