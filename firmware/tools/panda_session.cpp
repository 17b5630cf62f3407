#include "firmware/tools/panda_session.hpp"

#include "control/kinematics/forward_kinematics.hpp"
#include "firmware/executive/deterministic_executive.hpp"
#include "firmware/executive/panda_runtime.hpp"
#include "firmware/runtime/steady_stopwatch.hpp"
#include "firmware/tasks/pkc_planner.hpp"
#include "hal/canopen/canopen_joint_interface.hpp"
#include "hal/canopen/cob_id.hpp"
#include "hal/canopen/panda_network.hpp"

#include <algorithm>
#include <array>

namespace pkc::tools {
namespace {

using namespace pkc::firmware;

constexpr models::Panda kPanda = models::panda();
constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kBringUpLimitNs = 2'000 * kMs;

// The HAL's CANopen joint interface on the backend's ports, the backend advanced to each read.
class SessionJoints final : public hal::JointInterface<7> {
public:
  explicit SessionJoints(CanBackend& backend)
      : backend_(&backend),
        joints_(hal::canopen::kPandaBuses, backend.ports(), hal::canopen::kPandaDrives, hal::canopen::kPandaTiming)
  {
  }

  // Power-on to operation enabled, holding the measured pose; returns the time it is ready, or -1.
  std::int64_t bring_up()
  {
    if (joints_.start(0) != hal::canopen::BusLoadStatus::ok) {
      return -1;
    }
    joints_.request(hal::JointRequest::enable);
    std::array<hal::JointState, 7> states{};
    std::array<hal::JointTarget, 7> hold{};
    for (std::int64_t t = 0; t < kBringUpLimitNs; t += kMs) {
      read(t, states);
      for (std::size_t i = 0; i < 7; ++i) {
        hold[i] = hal::JointTarget{states[i].valid ? states[i].position : kPanda.q_comfort[i], 0.0};
      }
      write(t, hold);
      if (joints_.ready() && std::all_of(states.begin(), states.end(), [](const hal::JointState& s) { return s.valid; })) {
        return t + kMs;
      }
    }
    return -1;
  }

  void read(std::int64_t now_ns, std::array<hal::JointState, 7>& states) override
  {
    backend_->advance_to(now_ns);
    joints_.read(now_ns, states);
    last_states_ = states;
  }
  void write(std::int64_t now_ns, const std::array<hal::JointTarget, 7>& targets) override { joints_.write(now_ns, targets); }
  void request(hal::JointRequest request) override { joints_.request(request); }
  [[nodiscard]] hal::JointHealth health(std::size_t joint) const override { return joints_.health(joint); }
  [[nodiscard]] bool ready() const override { return joints_.ready(); }
  [[nodiscard]] const std::array<hal::JointState, 7>& last_states() const { return last_states_; }

private:
  CanBackend* backend_;
  hal::canopen::CanopenJointInterface<7> joints_;
  std::array<hal::JointState, 7> last_states_{};
};

const char* stop_reason_name(StopReason reason)
{
  switch (reason) {
  case StopReason::none:
    return "";
  case StopReason::non_finite:
    return "non-finite value";
  case StopReason::joint_out_of_limits:
    return "joint out of limits";
  case StopReason::following_error:
    return "following error";
  case StopReason::overspeed:
    return "joint overspeed";
  case StopReason::stale_plan:
    return "stale plan";
  case StopReason::hal_fault:
    return "HAL fault";
  case StopReason::singular:
    return "singular configuration";
  case StopReason::overrun:
    return "servo overrun";
  }
  return "unknown";
}

// The servo, planner and MPC task of one method, built once per session (static storage on the
// target; here on the heap, before the run).
template <typename Servo, typename Planner, typename Mpc, typename PlanBuffer>
struct Runtime {
  using ServoTask = Servo;
  using MpcTask = Mpc;

  template <typename... PlannerArgs>
  Runtime(const panda::Reference& reference, const ServoSettings& servo_settings, hal::JointInterface<7>& joints,
          PlannerArgs&&... planner_args)
      : servo(kPanda, reference, servo_settings, joints, plans, snapshots),
        planner(kPanda, reference, planner_args...),
        mpc(kPanda, reference, servo_settings, MpcTaskSettings{}, planner, plans, snapshots)
  {
  }

  PlanBuffer plans;
  panda::SnapshotBuffer snapshots;
  Servo servo;
  Planner planner;
  Mpc mpc;
};

template <typename R>
void run_frames(Method method, R& runtime, SessionJoints& joints, const panda::Reference& reference,
                std::int64_t duration_ns, std::int64_t until_ns, SessionResult& result)
{
  const SteadyStopwatch watch;
  const bool with_mpc = uses_mpc(method);
  using Executive = DeterministicExecutive<typename R::ServoTask, typename R::MpcTask, SteadyStopwatch>;
  Executive executive(default_schedule(), runtime.servo, with_mpc ? &runtime.mpc : nullptr, watch, result.ready_ns);
  if (runtime.servo.start(result.ready_ns) != ServoStartStatus::ok) {
    result.came_up = false;
    return;
  }
  if (executive.validate() != ScheduleStatus::ok) {
    result.stop_reason = "the executive ran nothing: the schedule and the tasks' periods disagree";
    return;
  }
  for (std::int64_t elapsed = 0; elapsed < duration_ns && executive.now_ns() <= until_ns; elapsed += kMs) {
    const std::int64_t t = executive.now_ns();
    executive.run_frames(1);
    ++result.frames;
    const double m = runtime.servo.manipulability();
    if (elapsed == 0) {
      result.m0 = m;
      result.m_min = m;
    }
    if (m < result.m_min) {
      result.m_min = m;
      result.t_m_min = static_cast<double>(t - result.ready_ns) * 1e-9;
    }
    Eigen::Matrix<double, 7, 1> q_measured;
    for (int i = 0; i < 7; ++i) {
      q_measured(i) = joints.last_states()[static_cast<std::size_t>(i)].position;
    }
    FrameKinematics<7> frames;
    forward_kinematics(kPanda, q_measured, frames);
    // The sample read at t was taken at the previous SYNC and lags the command by ~2 ms.
    const double error = (reference.at(t - 2 * kMs).pose.position - flange_pose(frames).position).norm();
    result.max_tracking_error = std::max(result.max_tracking_error, elapsed >= 2 * kMs ? error : 0.0);
  }
  result.plans = runtime.mpc.plans_published();
  result.previous_plan_fallbacks = runtime.mpc.previous_plan_fallbacks();
  result.asc_fallbacks = runtime.servo.asc_fallbacks();
  result.deadline_misses = runtime.mpc.deadline_misses();
  result.mpc_failures = runtime.mpc.log().total(EventKind::mpc_failed) + runtime.mpc.log().total(EventKind::mpc_invalid_plan);
  result.stop_reason = stop_reason_name(runtime.servo.stop_reason());
  result.stats = executive.stats();
}

}  // namespace

const char* method_label(Method method)
{
  switch (method) {
  case Method::rmrc:
    return "RMRC";
  case Method::asc:
    return "ASC k=50 (servo)";
  case Method::asc_planner:
    return "ASC planner (MPC)";
  case Method::pkc:
    return "PKC (MPC)";
  case Method::pkc_nullspace:
    return "PKC nullspace (MPC)";
  }
  return "?";
}

const char* method_option(Method method)
{
  switch (method) {
  case Method::rmrc:
    return "rmrc";
  case Method::asc:
    return "asc";
  case Method::asc_planner:
    return "asc-planner";
  case Method::pkc:
    return "pkc";
  case Method::pkc_nullspace:
    return "pkc-nullspace";
  }
  return "?";
}

std::optional<Method> parse_method(std::string_view option)
{
  for (const Method m : kAllMethods) {
    if (option == method_option(m)) {
      return m;
    }
  }
  return std::nullopt;
}

LoopbackBackend::LoopbackBackend()
    : network_(hal::canopen::kPandaBuses, hal::canopen::kPandaDrives,
               [](std::size_t joint, hal::sim::SimulatedDriveConfig& config) {
                 config.initial_position = kPanda.q_comfort[joint];
                 config.position_min = kPanda.q_min[joint] - 0.05;
                 config.position_max = kPanda.q_max[joint] + 0.05;
                 config.velocity_limit = kPanda.qd_max[joint] * 1.1;
               })
{
}

bool LoopbackBackend::record_to(const std::filesystem::path& directory, const std::string& prefix, std::string& error)
{
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (ec) {
    error = directory.string() + ": " + ec.message();
    return false;
  }
  const std::span<hal::CanPort* const> ports = network_.master_ports();
  for (std::size_t b = 0; b < ports.size(); ++b) {
    const std::string bus = hal::canopen::kPandaBuses[b].name;
    std::filesystem::path path = directory / (prefix + bus + ".log");
    auto file = std::make_unique<std::ofstream>(path);
    if (!*file) {
      error = path.string() + ": cannot be written";
      return false;
    }
    auto writer = std::make_unique<hal::CandumpWriter>(*file);
    recorders_.push_back(
        std::make_unique<hal::RecordingCanPort>(*ports[b], *writer, bus, clock_.source(), hal::RecordedRxTime::clock));
    recorded_ports_.push_back(recorders_.back().get());
    files_.push_back(std::move(file));
    writers_.push_back(std::move(writer));
    paths_.push_back(std::move(path));
  }
  return true;
}

std::span<hal::CanPort* const> LoopbackBackend::ports()
{
  return recorded_ports_.empty() ? network_.master_ports() : std::span<hal::CanPort* const>(recorded_ports_);
}

void LoopbackBackend::advance_to(std::int64_t t_ns)
{
  clock_.set(t_ns);
  network_.advance_to(t_ns);
}

std::uint32_t LoopbackBackend::record_failures() const
{
  std::uint32_t failures = 0;
  for (const auto& r : recorders_) {
    failures += r->log_failures();
  }
  for (const auto& f : files_) {
    f->flush();
    failures += f->good() ? 0U : 1U;
  }
  return failures;
}

ReplayBackend::ReplayBackend(std::span<const hal::CandumpRecord> log) : log_(log), origin_ns_(hal::first_timestamp_ns(log))
{
  for (const hal::CandumpRecord& r : log) {
    end_ns_ = std::max(end_ns_, r.timestamp_ns - origin_ns_);
  }
  for (const hal::canopen::BusConfig& bus : hal::canopen::kPandaBuses) {
    hal::ReplayConfig config;
    config.log_interface = bus.name;
    config.log_time_at_clock_zero_ns = origin_ns_;
    config.supports_fd = bus.bitrate.fd();
    ports_.push_back(std::make_unique<hal::ReplayCanPort>(log, config, clock_.source()));
    port_ptrs_.push_back(ports_.back().get());
  }
}

void ReplayBackend::advance_to(std::int64_t t_ns)
{
  check(last_t_ns_);  // what the previous tick sent
  clock_.set(t_ns);
  last_t_ns_ = t_ns;
}

void ReplayBackend::check(std::int64_t t_ns)
{
  if (first_) {
    return;
  }
  for (std::size_t b = 0; b < ports_.size(); ++b) {
    const std::optional<hal::ReplayMismatch>& m = ports_[b]->first_mismatch();
    if (m) {
      first_ = ReplayDifference{t_ns + origin_ns_, hal::canopen::kPandaBuses[b].name, m->sent_index, m->expected,
                                m->actual};
      return;  // buses are checked after every tick: the first bus with a difference in the earliest tick
    }
  }
}

void ReplayBackend::finish()
{
  check(last_t_ns_);
  if (first_) {
    return;
  }
  // A recorded send the replay never made: the first tx record of the bus after those sent.
  for (std::size_t b = 0; b < ports_.size(); ++b) {
    if (ports_[b]->unsent_expected() == 0) {
      continue;
    }
    const std::string bus = hal::canopen::kPandaBuses[b].name;
    const std::size_t sent = ports_[b]->status().tx_frames;
    std::size_t seen = 0;
    for (const hal::CandumpRecord& r : log_) {
      if (r.interface != bus || r.direction != hal::CanDirection::tx) {
        continue;
      }
      if (seen++ == sent) {
        first_ = ReplayDifference{r.timestamp_ns, bus, sent, r, std::nullopt};
        return;
      }
    }
  }
}

std::size_t ReplayBackend::frames_sent() const
{
  std::size_t n = 0;
  for (const auto& p : ports_) {
    n += p->status().tx_frames;
  }
  return n;
}

std::size_t ReplayBackend::frames_received() const
{
  std::size_t n = 0;
  for (const auto& p : ports_) {
    n += p->status().rx_frames;
  }
  return n;
}

SessionResult run_session(Method method, CanBackend& backend, std::int64_t duration_ns, std::int64_t until_ns)
{
  SessionResult result;
  result.method = method;
  auto joints = std::make_unique<SessionJoints>(backend);
  result.ready_ns = joints->bring_up();
  if (result.ready_ns < 0) {
    return result;
  }
  result.came_up = true;
  ChainEvaluation<7, 6> eval;
  const Eigen::Matrix<double, 7, 1> q_cmf(kPanda.q_comfort.data());
  evaluate_chain(kPanda, q_cmf, PseudoInverseSettings{}, Derivatives::none, eval);
  const panda::Trajectory trajectory(eval.pose, Eigen::Vector3d(0.15, 0.55, 0.20), 6.0);
  const panda::Reference reference{&trajectory, result.ready_ns};

  ServoSettings servo_settings;
  servo_settings.expect_plans = uses_mpc(method);
  servo_settings.fallback = method == Method::rmrc ? AscLaw{} : manipulability_asc(50.0);

  if (method == Method::pkc) {
    using R = Runtime<panda::PkcServo, panda::PkcPlanner, panda::PkcMpc, panda::PkcPlanBuffer>;
    auto runtime = std::make_unique<R>(reference, servo_settings, *joints, panda::kManipulabilityObjective, PkcSettings{},
                                       panda::pkc_settings());
    run_frames(method, *runtime, *joints, reference, duration_ns, until_ns, result);
  } else if (method == Method::pkc_nullspace) {
    using R = Runtime<panda::PkcServo, panda::PkcNullspacePlanner, panda::PkcNullspaceMpc, panda::PkcPlanBuffer>;
    auto runtime = std::make_unique<R>(reference, servo_settings, *joints, panda::kManipulabilityObjective, PkcSettings{},
                                       panda::pkc_settings());
    run_frames(method, *runtime, *joints, reference, duration_ns, until_ns, result);
  } else {
    AscPlannerSettings planner_settings;
    planner_settings.law = manipulability_asc(50.0);
    using R = Runtime<panda::Servo, panda::Planner, panda::Mpc, panda::PlanBuffer>;
    auto runtime = std::make_unique<R>(reference, servo_settings, *joints, planner_settings);
    run_frames(method, *runtime, *joints, reference, duration_ns, until_ns, result);
  }
  return result;
}

bool sent_by_master(const hal::CanFrame& frame)
{
  if (frame.extended || frame.error) {
    return false;
  }
  // CiA 301 predefined connection set (hal/canopen/cob_id.hpp): function code in bits 10..7,
  // node id in bits 6..0.
  const std::uint32_t function = frame.id & 0x780U;
  const std::uint32_t node = frame.id & 0x07FU;
  if (frame.id == hal::canopen::kNmtCobId || frame.id == hal::canopen::kSyncCobId) {
    return true;
  }
  const bool rpdo = function == hal::canopen::rpdo_cob_id(0, 0) || function == hal::canopen::rpdo_cob_id(1, 0) ||
                    function == hal::canopen::rpdo_cob_id(2, 0) || function == hal::canopen::rpdo_cob_id(3, 0);
  return node != 0 && (rpdo || function == hal::canopen::sdo_request_cob_id(0));
}

bool read_logs(std::span<const std::filesystem::path> files, std::vector<hal::CandumpRecord>& log, std::string& error,
               std::uint64_t* dropped_frames)
{
  if (dropped_frames != nullptr) {
    *dropped_frames = 0;
  }
  for (const std::filesystem::path& path : files) {
    std::ifstream in(path);
    if (!in) {
      error = path.string() + ": cannot be opened";
      return false;
    }
    const std::size_t first = log.size();
    // canplayer (can-utils canplayer.c) reads only lines that start with '(' and skips the rest
    // as comments, so a log it plays may hold them.
    const hal::CandumpReadResult read = hal::read_candump_log(in, log, hal::CandumpOtherLines::skipped);
    if (read.status != hal::CandumpReadStatus::end_of_log) {
      error = path.string() + ": " + (read.message.empty() ? std::string("read error") : read.message);
      return false;
    }
    if (dropped_frames != nullptr) {
      *dropped_frames += read.dropped_frames;
    }
    const auto file_records = std::span(log).subspan(first);
    const bool has_directions = std::any_of(file_records.begin(), file_records.end(), [](const hal::CandumpRecord& r) {
      return r.direction != hal::CanDirection::unspecified;
    });
    if (!has_directions) {
      for (hal::CandumpRecord& r : file_records) {
        r.direction = sent_by_master(r.frame) ? hal::CanDirection::tx : hal::CanDirection::rx;
      }
    }
  }
  return true;
}

ReplayResult replay_session(Method method, std::span<const hal::CandumpRecord> log)
{
  ReplayBackend backend(log);
  ReplayResult result;
  result.session = run_session(method, backend, std::numeric_limits<std::int64_t>::max(), backend.end_ns());
  backend.finish();
  result.frames_sent = backend.frames_sent();
  result.frames_received = backend.frames_received();
  result.first_difference = backend.first_difference();
  result.log_origin_ns = backend.origin_ns();
  return result;
}

std::string describe_frame(const std::string& bus, const hal::CanFrame& frame)
{
  std::string line;
  if (!hal::format_candump_line(0, bus, frame, hal::CanDirection::unspecified, line)) {
    return bus + " (frame not representable in a candump log)";
  }
  // "(0000000000.000000) can0 201##1..." -> "can0 201##1..."
  const std::size_t space = line.find(' ');
  line = line.substr(space + 1);
  if (!line.empty() && line.back() == '\n') {
    line.pop_back();
  }
  return line;
}

}  // namespace pkc::tools
