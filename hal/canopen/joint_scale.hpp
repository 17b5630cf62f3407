#pragma once
// Joint radians <-> drive increments. A joint at q (rad) is at
//   counts = round(sign * (q - offset) * counts_per_revolution * gear_ratio / (2 pi))
// increments of the drive's encoder (motor side, before the gear). Rounding is to nearest,
// ties away from zero (std::llround); a radian value therefore comes back within half an
// increment, and every increment value comes back exactly (the double error of
// offset + sign * counts * scale is below 1e-6 increments for |counts| < 2^31, far from 0.5).
// Values outside int32 are refused, not wrapped. Velocities use the same scale per second.

#include <cstdint>

namespace pkc::hal::canopen {

struct JointScale {
  std::int32_t counts_per_revolution = 1;  // encoder increments per motor revolution
  double gear_ratio = 1.0;                 // motor revolutions per joint revolution
  std::int8_t sign = 1;                    // +1 or -1: drive direction vs. joint direction
  double offset_rad = 0.0;                 // joint angle at which the drive reads 0

  [[nodiscard]] double counts_per_rad() const;
  [[nodiscard]] double rad_per_count() const { return 1.0 / counts_per_rad(); }

  // False (counts untouched) when the result does not fit int32 or q is not finite.
  bool position_to_counts(double q_rad, std::int32_t& counts) const;
  [[nodiscard]] double counts_to_position(std::int32_t counts) const;
  bool velocity_to_counts(double qd_rad_s, std::int32_t& counts_per_s) const;
  [[nodiscard]] double counts_to_velocity(std::int32_t counts_per_s) const;
};

}  // namespace pkc::hal::canopen
