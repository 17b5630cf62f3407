#pragma once
// A drive network in loopback simulation: one VirtualCanBus per configured bus, one master
// endpoint per bus, and one SimulatedDrive per configured joint on its bus. advance_to() runs the
// event loop under the virtual clock: every frame delivery, boot-up and heartbeat happens at its
// own time, and drives answer at the instant they receive (zero processing time).

#include "hal/canopen/network_config.hpp"
#include "hal/sim/simulated_drive.hpp"
#include "hal/sim/virtual_can_bus.hpp"

#include <functional>
#include <memory>
#include <span>
#include <vector>

namespace pkc::hal::sim {

class LoopbackDriveNetwork {
public:
  // `customize(joint, config)` may change each drive's simulation parameters before it is built.
  LoopbackDriveNetwork(std::span<const canopen::BusConfig> buses, std::span<const canopen::DriveConfig> drives,
                       const std::function<void(std::size_t, SimulatedDriveConfig&)>& customize = {});

  // Ports for the master, ports[b] on bus b.
  [[nodiscard]] std::span<CanPort* const> master_ports() { return master_ports_; }
  [[nodiscard]] VirtualCanBus& bus(std::size_t index) { return *buses_[index]; }
  [[nodiscard]] SimulatedDrive& drive(std::size_t joint) { return *drives_[joint]; }
  [[nodiscard]] std::size_t drive_count() const { return drives_.size(); }

  void advance_to(std::int64_t t_ns);
  [[nodiscard]] std::int64_t now() const { return now_; }

private:
  std::vector<std::unique_ptr<VirtualCanBus>> buses_;
  std::vector<CanPort*> master_ports_;
  std::vector<std::unique_ptr<SimulatedDrive>> drives_;
  std::int64_t now_ = 0;
};

}  // namespace pkc::hal::sim
