#pragma once
// Fault injection for the MPC task: the ASC planner, except in chosen MPC cycles, where it
// reports failure, returns a NaN control, or stalls for extra work units before planning.

#include "firmware/executive/panda_runtime.hpp"

#include <cstdint>
#include <limits>

namespace pkc::test {

// The invalid plans (non_finite, zero_spacing, too_many_nodes) come from a planner reporting done.
enum class PlannerFault : std::uint8_t { none, fail, non_finite, zero_spacing, too_many_nodes, stall };

struct PlannerScript {
  std::uint32_t first_cycle = 0xFFFFFFFF;  // faulty cycles: [first_cycle, last_cycle]
  std::uint32_t last_cycle = 0xFFFFFFFF;
  PlannerFault fault = PlannerFault::none;
  int stall_units = 0;
};

class ScriptedPlanner {
public:
  using Plan = firmware::panda::Plan;

  ScriptedPlanner(const models::Panda& model, const firmware::panda::Reference& reference,
                  const firmware::AscPlannerSettings& settings, const PlannerScript& script)
      : inner_(model, reference, settings), script_(script)
  {
  }

  void begin(const firmware::MpcSnapshot<7>& snapshot, std::int64_t plan_start_ns)
  {
    faulty_ = snapshot.cycle >= script_.first_cycle && snapshot.cycle <= script_.last_cycle;
    stall_left_ = faulty_ && script_.fault == PlannerFault::stall ? script_.stall_units : 0;
    inner_.begin(snapshot, plan_start_ns);
  }

  firmware::PlannerStatus step(int work_units)
  {
    if (stall_left_ > 0) {
      stall_left_ -= work_units;
      return firmware::PlannerStatus::running;
    }
    const firmware::PlannerStatus status = inner_.step(work_units);
    if (status != firmware::PlannerStatus::done || !faulty_) {
      return status;
    }
    if (script_.fault == PlannerFault::fail) {
      return firmware::PlannerStatus::failed;
    }
    plan_ = inner_.plan();
    if (script_.fault == PlannerFault::non_finite) {
      plan_.u[3](2) = std::numeric_limits<double>::quiet_NaN();
    } else if (script_.fault == PlannerFault::zero_spacing) {
      plan_.node_spacing_ns = 0;  // the servo would divide by it when interpolating
    } else if (script_.fault == PlannerFault::too_many_nodes) {
      plan_.node_count = Plan::max_nodes + 1;  // past the end of the control array
    }
    return status;
  }

  [[nodiscard]] const Plan& plan() const { return invalid_plan() ? plan_ : inner_.plan(); }

private:
  [[nodiscard]] bool invalid_plan() const
  {
    return faulty_ && (script_.fault == PlannerFault::non_finite || script_.fault == PlannerFault::zero_spacing ||
                       script_.fault == PlannerFault::too_many_nodes);
  }

  firmware::panda::Planner inner_;
  PlannerScript script_;
  bool faulty_ = false;
  int stall_left_ = 0;
  Plan plan_;
};

}  // namespace pkc::test
