#pragma once
// One run of the panda-manipulability scenario (shared/spec/scenarios.md) on the deterministic
// executive, with the servo talking CiA 402 to the Panda's drive network (hal/canopen) over
// whatever CAN ports a backend provides: the loopback simulation (optionally recorded to one
// candump log per bus) or a replay of such logs. pkc-demo and pkc-replay both run this, so a
// replay re-runs exactly the code that was recorded. Host code, not core.

#include "firmware/executive/executive_stats.hpp"
#include "hal/can/can_clock.hpp"
#include "hal/can/can_port.hpp"
#include "hal/can/candump_log.hpp"
#include "hal/can/recording_can_port.hpp"
#include "hal/can/replay_can_port.hpp"
#include "hal/sim/loopback_drive_network.hpp"

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace pkc::tools {

enum class Method : std::uint8_t {
  rmrc,         // u = 0
  asc,          // servo-side ASC, u = 50 grad l_MM
  asc_planner,  // MPC task with the ASC planner (16-node plans)
  pkc,          // MPC task with the PKC (15-node plans, B3 settings)
  pkc_nullspace,  // the same PKC in nullspace coordinates (one variable per node)
};

inline constexpr Method kAllMethods[] = {Method::rmrc, Method::asc, Method::asc_planner, Method::pkc,
                                         Method::pkc_nullspace};

// Whether the method runs the MPC task (and the servo follows its plans).
[[nodiscard]] constexpr bool uses_mpc(Method method) { return method != Method::rmrc && method != Method::asc; }

[[nodiscard]] const char* method_label(Method method);   // "ASC k=50 (servo)"
[[nodiscard]] const char* method_option(Method method);  // "asc", as on the command line
[[nodiscard]] std::optional<Method> parse_method(std::string_view option);

// The master's CAN ports and the world behind them, advanced to each servo tick's time.
class CanBackend {
public:
  virtual ~CanBackend() = default;
  [[nodiscard]] virtual std::span<hal::CanPort* const> ports() = 0;
  virtual void advance_to(std::int64_t t_ns) = 0;
};

// The loopback drive network (two CAN FD buses, seven simulated drives). With a record
// directory, every master port is wrapped in a RecordingCanPort writing <prefix><bus>.log, both
// directions stamped with the session clock, so a replay is exact to the tick.
class LoopbackBackend final : public CanBackend {
public:
  LoopbackBackend();
  // Starts recording; call before the session is built. False (with a message) if a file fails.
  bool record_to(const std::filesystem::path& directory, const std::string& prefix, std::string& error);
  [[nodiscard]] std::span<hal::CanPort* const> ports() override;
  void advance_to(std::int64_t t_ns) override;
  [[nodiscard]] std::vector<std::filesystem::path> recorded_files() const { return paths_; }
  [[nodiscard]] std::uint32_t record_failures() const;

private:
  hal::sim::LoopbackDriveNetwork network_;
  hal::VirtualClock clock_;
  std::vector<std::filesystem::path> paths_;
  std::vector<std::unique_ptr<std::ofstream>> files_;
  std::vector<std::unique_ptr<hal::CandumpWriter>> writers_;
  std::vector<std::unique_ptr<hal::RecordingCanPort>> recorders_;
  std::vector<hal::CanPort*> recorded_ports_;
};

// A sent frame that differs from the log, or a recorded send the replay did not make.
struct ReplayDifference {
  std::int64_t t_ns = 0;       // log time of the tick that sent it (or of the recorded send not made)
  std::string bus;             // the log's interface name
  std::size_t sent_index = 0;  // 0-based index among the frames sent on that bus
  std::optional<hal::CandumpRecord> expected;  // empty: the log has no more frames sent on the bus
  std::optional<hal::CanFrame> actual;         // empty: the replay did not send the recorded frame
};

// The Panda's buses played back from logs: bus b plays the log interface named like the Panda's
// bus b ("can0", "can1"); log time first_timestamp_ns(log) is session time 0 on every bus.
class ReplayBackend final : public CanBackend {
public:
  explicit ReplayBackend(std::span<const hal::CandumpRecord> log);
  [[nodiscard]] std::span<hal::CanPort* const> ports() override { return port_ptrs_; }
  void advance_to(std::int64_t t_ns) override;

  // Session time of the last record: the replay runs up to and including that tick.
  [[nodiscard]] std::int64_t end_ns() const { return end_ns_; }
  // Log time of session time 0.
  [[nodiscard]] std::int64_t origin_ns() const { return origin_ns_; }
  // Checks every bus once more (the last tick's sends, recorded sends never made).
  void finish();
  [[nodiscard]] const std::optional<ReplayDifference>& first_difference() const { return first_; }
  [[nodiscard]] std::size_t frames_sent() const;
  [[nodiscard]] std::size_t frames_received() const;

private:
  void check(std::int64_t t_ns);

  std::span<const hal::CandumpRecord> log_;
  hal::VirtualClock clock_;
  std::vector<std::unique_ptr<hal::ReplayCanPort>> ports_;
  std::vector<hal::CanPort*> port_ptrs_;
  std::int64_t origin_ns_ = 0;
  std::int64_t end_ns_ = 0;
  std::int64_t last_t_ns_ = 0;
  std::optional<ReplayDifference> first_;
};

// What one session achieved and how long its tasks took on this machine.
struct SessionResult {
  Method method = Method::rmrc;
  bool came_up = false;             // drives reached operation enabled and the servo started
  std::int64_t ready_ns = -1;       // session time the drives were ready (trajectory time 0)
  std::int64_t frames = 0;          // servo ticks run after bring-up
  double m0 = 0.0;
  double m_min = 0.0;
  double t_m_min = 0.0;             // trajectory time of the minimum [s]
  double max_tracking_error = 0.0;  // |w_d - w(q_measured)| position [m], the sample lagging ~2 ms
  std::uint32_t plans = 0;
  std::uint32_t previous_plan_fallbacks = 0;
  std::uint32_t asc_fallbacks = 0;
  std::uint32_t deadline_misses = 0;
  std::uint32_t mpc_failures = 0;   // planner failed or returned a non-finite plan
  std::string stop_reason;          // empty unless the safety monitor stopped the arm
  firmware::ExecutiveStats stats;
};

// Brings the drives up, then runs `duration_ns` of the scenario (or up to and including the tick
// at until_ns, whichever comes first).
SessionResult run_session(Method method, CanBackend& backend, std::int64_t duration_ns,
                          std::int64_t until_ns = std::numeric_limits<std::int64_t>::max());

// Reads candump logs (one per bus, or one with all buses) into one record list; false with
// "<file>: line N: <reason>" (or the open failure) in `error`. As canplayer does, a line that
// does not start with '(' holds no frame and is skipped (a comment). A file without any direction
// suffix (plain candump -l on the bus) gets its directions from the CANopen identifiers: what the
// master sends (NMT, SYNC, RPDOs, SDO requests) is tx, the rest rx. `dropped_frames`, if given,
// receives the frames candump reported lost (its DROPCOUNT lines), summed over the files.
bool read_logs(std::span<const std::filesystem::path> files, std::vector<hal::CandumpRecord>& log, std::string& error,
               std::uint64_t* dropped_frames = nullptr);

struct ReplayResult {
  SessionResult session;
  std::size_t frames_sent = 0;      // frames the master sent during the replay, each compared
  std::size_t frames_received = 0;  // recorded frames fed to the master
  std::int64_t log_origin_ns = 0;   // log time of session time 0 (the log's first record)
  std::optional<ReplayDifference> first_difference;
};

// Re-runs the session against the recorded traffic and compares every frame the master sends.
ReplayResult replay_session(Method method, std::span<const hal::CandumpRecord> log);

// True for the frames a CANopen master sends in the CiA 301 predefined connection set.
[[nodiscard]] bool sent_by_master(const hal::CanFrame& frame);

// "can0 201##1..." : a frame as a candump log shows it (without the time).
[[nodiscard]] std::string describe_frame(const std::string& bus, const hal::CanFrame& frame);

}  // namespace pkc::tools
