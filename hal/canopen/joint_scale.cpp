#include "hal/canopen/joint_scale.hpp"

#include <cmath>
#include <limits>
#include <numbers>

namespace pkc::hal::canopen {

namespace {

bool round_to_int32(double value, std::int32_t& out)
{
  // Compare before rounding: llround of a huge or non-finite value is undefined.
  constexpr double kLow = static_cast<double>(std::numeric_limits<std::int32_t>::min()) - 0.5;
  constexpr double kHigh = static_cast<double>(std::numeric_limits<std::int32_t>::max()) + 0.5;
  if (!(value > kLow && value < kHigh)) {
    return false;
  }
  out = static_cast<std::int32_t>(std::llround(value));
  return true;
}

}  // namespace

double JointScale::counts_per_rad() const
{
  return static_cast<double>(counts_per_revolution) * gear_ratio / (2.0 * std::numbers::pi);
}

bool JointScale::position_to_counts(double q_rad, std::int32_t& counts) const
{
  return round_to_int32(static_cast<double>(sign) * (q_rad - offset_rad) * counts_per_rad(), counts);
}

double JointScale::counts_to_position(std::int32_t counts) const
{
  return offset_rad + static_cast<double>(sign) * static_cast<double>(counts) / counts_per_rad();
}

bool JointScale::velocity_to_counts(double qd_rad_s, std::int32_t& counts_per_s) const
{
  return round_to_int32(static_cast<double>(sign) * qd_rad_s * counts_per_rad(), counts_per_s);
}

double JointScale::counts_to_velocity(std::int32_t counts_per_s) const
{
  return static_cast<double>(sign) * static_cast<double>(counts_per_s) / counts_per_rad();
}

}  // namespace pkc::hal::canopen
