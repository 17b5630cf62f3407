#include "hal/canopen/bus_load.hpp"

#include "hal/canopen/panda_network.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

namespace pkc::hal::canopen {
namespace {

constexpr BusConfig kClassic{"can0", BusBitrate{1'000'000, 0}};
constexpr BusConfig kFd{"can0", BusBitrate{1'000'000, 5'000'000}};

std::vector<DriveConfig> drives_on(std::initializer_list<std::uint8_t> buses)
{
  std::vector<DriveConfig> drives;
  std::uint8_t node = 1;
  for (const std::uint8_t bus : buses) {
    drives.push_back(DriveConfig{node++, bus, kPandaJointScale});
  }
  return drives;
}

CycleTiming at_hz(int hz)
{
  CycleTiming timing;
  timing.cycle_ns = 1'000'000'000 / hz;
  return timing;
}

TEST(BusLoad, OneClassicDriveLiesBetweenItsUnstuffedAndWorstCaseBounds)
{
  const std::array<std::uint8_t, 1> node = {1};
  const BusLoad load = bus_load(kClassic, node, at_hz(1000));
  // Per cycle: SYNC 47 bits, RPDO (6 bytes) 95, TPDO1 (6 bytes) 95, TPDO2 (4 bytes) 79 unstuffed;
  // stuffing adds at most floor((34 + 8n - 1) / 4): 8 + 20 + 20 + 16. At 1 us per bit, 1 ms cycle:
  // between 31.6 % and 38.0 %, plus the 1-byte heartbeat every 10 ms (55..66 bits: ~0.6 %).
  EXPECT_GE(load.load, 0.316 + 0.0055);
  EXPECT_LE(load.load, 0.380 + 0.0067);
}

TEST(BusLoad, PandaDefaultConfigurationPassesItsBudget)
{
  const BusLoadReport report = check_bus_load(kPandaBuses, kPandaDrives, kPandaTiming);
  ASSERT_EQ(report.status, BusLoadStatus::ok) << report.message.data();
  EXPECT_EQ(report.bus_count, 2u);
  EXPECT_EQ(report.buses[0].drives, 4);
  EXPECT_EQ(report.buses[1].drives, 3);
  EXPECT_LE(report.buses[0].load, kMaxBusLoad);
  EXPECT_EQ(report.message[0], '\0');
}

TEST(BusLoad, SevenDrivesAtOneKilohertzOnOneClassicBusAreRejectedWithAdvice)
{
  const std::array<BusConfig, 1> buses = {kClassic};
  const std::vector<DriveConfig> drives = drives_on({0, 0, 0, 0, 0, 0, 0});
  const BusLoadReport report = check_bus_load(buses, drives, at_hz(1000));
  ASSERT_EQ(report.status, BusLoadStatus::overloaded);
  const std::string message = report.message.data();
  EXPECT_NE(message.find("bus 0 (can0)"), std::string::npos) << message;
  EXPECT_NE(message.find("7 drives at 1000 Hz do not fit one 1000 kbit/s classic CAN bus"), std::string::npos)
      << message;
  EXPECT_NE(message.find("at most 2 drives fit"), std::string::npos) << message;
  EXPECT_NE(message.find("split across 4 buses"), std::string::npos) << message;
  EXPECT_GT(report.buses[0].load, 2.0);
}

TEST(BusLoad, OneFdBusForSevenDrivesAtOneKilohertzIsOverBudget)
{
  const std::array<BusConfig, 1> buses = {kFd};
  const std::vector<DriveConfig> drives = drives_on({0, 0, 0, 0, 0, 0, 0});
  const BusLoadReport report = check_bus_load(buses, drives, at_hz(1000));
  EXPECT_EQ(report.status, BusLoadStatus::overloaded) << report.buses[0].load;
  EXPECT_NE(std::string(report.message.data()).find("CAN FD bus"), std::string::npos);
}

TEST(BusLoad, RejectsInconsistentConfigurations)
{
  const std::array<BusConfig, 1> buses = {kClassic};
  std::vector<DriveConfig> drives = drives_on({0, 1});
  EXPECT_EQ(check_bus_load(buses, drives, at_hz(1000)).status, BusLoadStatus::invalid_configuration);
  drives = drives_on({0, 0});
  drives[1].node_id = drives[0].node_id;
  EXPECT_EQ(check_bus_load(buses, drives, at_hz(1000)).status, BusLoadStatus::invalid_configuration);
}

// The figures quoted in docs/hal.md; printed so the table can be regenerated.
TEST(BusLoad, PandaOptionsTable)
{
  struct Option {
    const char* name;
    std::vector<BusConfig> buses;
    std::vector<DriveConfig> drives;
    int hz;
    bool fits;
  };
  const std::vector<Option> options = {
      {"1 classic bus, 1 kHz", {kClassic}, drives_on({0, 0, 0, 0, 0, 0, 0}), 1000, false},
      {"2 classic buses (4+3), 1 kHz", {kClassic, kClassic}, drives_on({0, 0, 0, 0, 1, 1, 1}), 1000, false},
      {"1 classic bus, 250 Hz", {kClassic}, drives_on({0, 0, 0, 0, 0, 0, 0}), 250, true},
      {"2 classic buses (4+3), 500 Hz", {kClassic, kClassic}, drives_on({0, 0, 0, 0, 1, 1, 1}), 500, true},
      {"1 FD bus 1/5 Mbit/s, 1 kHz", {kFd}, drives_on({0, 0, 0, 0, 0, 0, 0}), 1000, false},
      {"1 FD bus 1/5 Mbit/s, 500 Hz", {kFd}, drives_on({0, 0, 0, 0, 0, 0, 0}), 500, true},
      {"2 FD buses (4+3), 1 kHz [default]", {kFd, kFd}, drives_on({0, 0, 0, 0, 1, 1, 1}), 1000, true},
  };
  for (const Option& option : options) {
    const BusLoadReport report = check_bus_load(option.buses, option.drives, at_hz(option.hz));
    std::printf("%-36s", option.name);
    for (std::size_t b = 0; b < report.bus_count; ++b) {
      std::printf("  bus %zu: %6.1f %% (%5.1f us/cycle)", b, 100.0 * report.buses[b].load,
                  static_cast<double>(report.buses[b].cyclic_ns) / 1000.0);
    }
    std::printf("  -> %s\n", report.status == BusLoadStatus::ok ? "fits" : "rejected");
    EXPECT_EQ(report.status == BusLoadStatus::ok, option.fits) << option.name;
  }
}

}  // namespace
}  // namespace pkc::hal::canopen
