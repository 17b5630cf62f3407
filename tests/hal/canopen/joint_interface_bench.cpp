// Per servo tick encode + decode of the CiA 402 master for the 7-joint Panda network: read()
// decodes one cycle's TPDOs (7 frames on two ports) and write() converts targets and encodes
// 7 RPDOs + 2 SYNCs. Ports are in-memory, so this is the master's CPU time alone.

#include "hal/canopen/canopen_joint_interface.hpp"
#include "hal/canopen/cia402_state.hpp"
#include "hal/canopen/cob_id.hpp"
#include "hal/canopen/nmt.hpp"
#include "hal/canopen/panda_network.hpp"
#include "hal/canopen/sdo.hpp"

#include <benchmark/benchmark.h>

#include <vector>

namespace {

using namespace pkc::hal;
using namespace pkc::hal::canopen;

// Replays the same received frames every cycle; counts and discards sent frames.
class CyclePort final : public CanPort {
public:
  CanIoResult send(const CanFrame&) override
  {
    ++sent_;
    return CanIoResult::ok;
  }
  CanIoResult receive(CanFrame& frame) override
  {
    if (next_ >= frames_.size()) {
      return CanIoResult::would_block;
    }
    frame = frames_[next_++];
    frame.timestamp_ns = stamp_ns_;
    return CanIoResult::ok;
  }
  [[nodiscard]] CanPortStatus status() const override { return {}; }
  [[nodiscard]] bool supports_fd() const override { return true; }

  void rewind() { next_ = 0; }
  std::vector<CanFrame> frames_;
  std::size_t next_ = 0;
  std::size_t sent_ = 0;
  std::int64_t stamp_ns_ = 0;  // receive timestamp given to every frame
};

// One drive's traffic per cycle: TPDO1 (operation enabled, position, velocity) and a heartbeat
// (sent every cycle here, more often than the real 10 ms, so the bench is a worst case).
void push_cycle_frames(CyclePort& port, std::uint8_t node)
{
  CanFrame tpdo = encode_rpdo(PdoLayout::fd, node, RpdoData{0x1237, 123456, -789});
  tpdo.id = tpdo_cob_id(0, node);
  port.frames_.push_back(tpdo);
  port.frames_.push_back(encode_heartbeat(node, NmtState::operational));
}

void BM_MasterTickSevenDrives(benchmark::State& state)
{
  std::array<CyclePort, 2> ports;
  std::array<CanPort*, 2> port_list = {&ports[0], &ports[1]};
  CanopenJointInterface<kPandaJoints> joints(kPandaBuses, port_list, kPandaDrives, kPandaTiming);
  joints.start(0);
  joints.request(JointRequest::enable);
  // Bring the master to running by feeding boot-ups and SDO acknowledgements.
  std::int64_t t = 0;
  std::array<JointState, kPandaJoints> states{};
  std::array<JointTarget, kPandaJoints> targets{};
  for (const DriveConfig& drive : kPandaDrives) {
    ports[drive.bus].frames_.push_back(encode_heartbeat(drive.node_id, NmtState::boot_up));
  }
  for (int k = 0; k < 60; ++k) {
    for (CyclePort& port : ports) {
      port.stamp_ns_ = t;
    }
    joints.read(t, states);
    for (CyclePort& port : ports) {
      port.frames_.clear();
      port.rewind();
    }
    for (std::size_t i = 0; i < kPandaJoints; ++i) {
      const DriveChannel& channel = joints.master().drive(i);
      if (channel.phase == DrivePhase::running) {
        push_cycle_frames(ports[channel.config.bus], channel.config.node_id);
      }
      if (channel.phase == DrivePhase::configuring) {
        SetupSequence steps;
        build_setup_sequence(PdoLayout::fd, channel.config.node_id, kPandaTiming, steps);
        // Every read finds the value the master wants, so no download_if_different step writes.
        const SdoStep& step = steps[channel.setup_step];
        ports[channel.config.bus].frames_.push_back(
            step.kind != SdoStepKind::download
                ? encode_sdo_upload_response(channel.config.node_id, step.index, step.subindex, step.value, 1)
                : encode_sdo_download_response(channel.config.node_id, step.index, step.subindex));
      }
    }
    joints.write(t, targets);
    t += 1'000'000;
  }
  // Steady state: each cycle every drive reports operation enabled plus position and velocity.
  for (CyclePort& port : ports) {
    port.frames_.clear();
  }
  for (const DriveConfig& drive : kPandaDrives) {
    push_cycle_frames(ports[drive.bus], drive.node_id);
  }
  for (auto _ : state) {
    for (CyclePort& port : ports) {
      port.rewind();
      port.stamp_ns_ = t;
    }
    joints.read(t, states);
    for (std::size_t i = 0; i < kPandaJoints; ++i) {
      targets[i].position = states[i].position + 1e-4;
      targets[i].velocity = 0.1;
    }
    joints.write(t, targets);
    benchmark::DoNotOptimize(states);
    t += 1'000'000;
  }
  if (!joints.ready()) {
    state.SkipWithError("master did not reach operation enabled");
  }
  state.counters["frames_sent_per_tick"] =
      benchmark::Counter(static_cast<double>(ports[0].sent_ + ports[1].sent_), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_MasterTickSevenDrives)->Repetitions(10)->ReportAggregatesOnly(true);

}  // namespace

BENCHMARK_MAIN();
