#include "hal/sim/loopback_drive_network.hpp"

#include <algorithm>

namespace pkc::hal::sim {

LoopbackDriveNetwork::LoopbackDriveNetwork(std::span<const canopen::BusConfig> buses,
                                           std::span<const canopen::DriveConfig> drives,
                                           const std::function<void(std::size_t, SimulatedDriveConfig&)>& customize)
{
  for (const canopen::BusConfig& config : buses) {
    buses_.push_back(std::make_unique<VirtualCanBus>(config.bitrate));
    master_ports_.push_back(&buses_.back()->add_endpoint());
  }
  for (std::size_t joint = 0; joint < drives.size(); ++joint) {
    const canopen::DriveConfig& drive = drives[joint];
    SimulatedDriveConfig config;
    config.node_id = drive.node_id;
    config.scale = drive.scale;
    config.fd_pdos = buses[drive.bus].bitrate.fd();
    if (customize) {
      customize(joint, config);
    }
    drives_.push_back(std::make_unique<SimulatedDrive>(config, buses_.at(drive.bus)->add_endpoint()));
  }
}

void LoopbackDriveNetwork::advance_to(std::int64_t t_ns)
{
  while (true) {
    std::int64_t next = INT64_MAX;
    for (const auto& bus : buses_) {
      if (const std::optional<std::int64_t> event = bus->next_event_ns()) {
        next = std::min(next, *event);
      }
    }
    for (const auto& drive : drives_) {
      next = std::min(next, drive->next_wake_ns());
    }
    if (next > t_ns) {
      break;
    }
    next = std::max(next, now_);
    for (const auto& bus : buses_) {
      bus->advance_to(next);
    }
    for (const auto& drive : drives_) {
      drive->poll(next);
    }
    now_ = next;
  }
  for (const auto& bus : buses_) {
    bus->advance_to(t_ns);
  }
  for (const auto& drive : drives_) {
    drive->poll(t_ns);
  }
  now_ = std::max(now_, t_ns);
}

}  // namespace pkc::hal::sim
