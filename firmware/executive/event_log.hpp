#pragma once
// What happened during a run, in fixed storage: a ring of the most recent events (older ones are
// overwritten and counted as dropped) plus a total per kind that never wraps.

#include <array>
#include <cstddef>
#include <cstdint>

namespace pkc::firmware {

enum class EventKind : std::uint8_t {
  plan_published,        // detail: plan sequence
  plan_activated,        // servo switched to a new plan; detail: sequence
  mpc_failed,            // planner reported failure; detail: MPC cycle
  // Planner returned a plan the servo must not take: a non-finite control, no or more than K
  // nodes, a spacing <= 0 or a start other than the job's deadline; detail: MPC cycle.
  mpc_invalid_plan,
  mpc_deadline_miss,     // job not done at its deadline; detail: MPC cycle
  mpc_aborted,           // job still running one major frame after its deadline; detail: MPC cycle
  mpc_release_skipped,   // release while the previous job was still running; detail: MPC cycle
  fallback_previous_plan,  // no new plan for this major frame, previous one still covers; detail: its sequence
  fallback_asc,          // no plan covers now: servo switched to the ASC law
  plan_of_earlier_epoch,  // servo dropped a plan predicted before its last stop; detail: sequence
  safety_stop,           // controlled stop started; detail: StopReason
  stopped,               // controlled stop reached standstill
  count_,
};

struct Event {
  std::int64_t t_ns = 0;
  EventKind kind = EventKind::plan_published;
  std::uint32_t detail = 0;
};

template <std::size_t Capacity>
class EventLog {
public:
  void record(std::int64_t t_ns, EventKind kind, std::uint32_t detail = 0)
  {
    ring_[next_ % Capacity] = Event{t_ns, kind, detail};
    ++next_;
    ++totals_[static_cast<std::size_t>(kind)];
  }

  [[nodiscard]] std::uint32_t total(EventKind kind) const { return totals_[static_cast<std::size_t>(kind)]; }
  [[nodiscard]] std::size_t size() const { return next_ < Capacity ? next_ : Capacity; }
  [[nodiscard]] std::size_t dropped() const { return next_ - size(); }
  // i = 0 is the oldest event still held.
  [[nodiscard]] const Event& operator[](std::size_t i) const { return ring_[(next_ - size() + i) % Capacity]; }

  // First event of `kind` still held, or nullptr.
  [[nodiscard]] const Event* first(EventKind kind) const
  {
    for (std::size_t i = 0; i < size(); ++i) {
      if ((*this)[i].kind == kind) {
        return &(*this)[i];
      }
    }
    return nullptr;
  }

private:
  std::array<Event, Capacity> ring_{};
  std::size_t next_ = 0;
  std::array<std::uint32_t, static_cast<std::size_t>(EventKind::count_)> totals_{};
};

}  // namespace pkc::firmware
