#pragma once
// Bus-load budget, computed once at startup from the frames every cycle needs on each bus:
// SYNC, one RPDO and the TPDO(s) per drive (their worst-case stuffed lengths, for the ids and
// lengths actually configured; see can_frame_bits.hpp), plus the drives' heartbeats averaged
// over their period. SDO and NMT traffic only happens during setup and is not budgeted.
// A bus above kMaxBusLoad is rejected with a message that names the bus, its load and what fits.

#include "hal/canopen/network_config.hpp"

#include <array>
#include <cstdint>
#include <span>

namespace pkc::hal::canopen {

inline constexpr double kMaxBusLoad = 0.80;

struct BusLoad {
  std::uint8_t drives = 0;
  std::int64_t cyclic_ns = 0;     // bus time of one cycle's SYNC + PDOs
  double heartbeat_load = 0.0;    // fraction of the bus used by heartbeats
  double load = 0.0;              // total fraction of the bus
};

enum class BusLoadStatus : std::uint8_t { ok, overloaded, invalid_configuration };

struct BusLoadReport {
  BusLoadStatus status = BusLoadStatus::ok;
  std::array<BusLoad, kMaxBuses> buses{};
  std::size_t bus_count = 0;
  std::array<char, 400> message{};  // empty when ok; NUL-terminated
};

// Load of one bus carrying the drives with these node ids.
BusLoad bus_load(const BusConfig& bus, std::span<const std::uint8_t> node_ids, const CycleTiming& timing);

BusLoadReport check_bus_load(std::span<const BusConfig> buses, std::span<const DriveConfig> drives,
                             const CycleTiming& timing);

}  // namespace pkc::hal::canopen
