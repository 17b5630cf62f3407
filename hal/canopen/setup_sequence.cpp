#include "hal/canopen/setup_sequence.hpp"

#include "hal/canopen/cob_id.hpp"
#include "hal/canopen/object_index.hpp"

namespace pkc::hal::canopen {

std::size_t build_setup_sequence(PdoLayout layout, std::uint8_t node, const CycleTiming& timing,
                                 SetupSequence& steps)
{
  // Milliseconds and microseconds first, the time bases drives document most; then 10^-4 and
  // 10^-5, which a period such as 500 us needs (500 digits do not fit the u8 at 10^-6).
  struct TimeBase {
    std::int64_t ns;
    std::int8_t exponent;
  };
  constexpr TimeBase kTimeBases[] = {{1'000'000, -3}, {1'000, -6}, {100'000, -4}, {10'000, -5}};
  std::uint8_t period_value = 0;
  std::int8_t period_exponent = 0;
  for (const TimeBase& base : kTimeBases) {
    if (timing.cycle_ns > 0 && timing.cycle_ns % base.ns == 0 && timing.cycle_ns / base.ns <= 255) {
      period_value = static_cast<std::uint8_t>(timing.cycle_ns / base.ns);
      period_exponent = base.exponent;
      break;
    }
  }
  if (period_value == 0) {
    return 0;
  }
  std::size_t count = 0;
  auto write = [&](std::uint16_t index, std::uint8_t subindex, std::uint8_t size, std::uint32_t value) {
    steps[count++] = SdoStep{SdoStepKind::download, index, subindex, size, value};
  };
  write(od::kProducerHeartbeatTime, 0, 2, timing.heartbeat_period_ms);
  write(od::kModesOfOperation, 0, 1, static_cast<std::uint8_t>(od::kModeCyclicSynchronousPosition));
  steps[count++] = SdoStep{SdoStepKind::upload_expect, od::kModesOfOperationDisplay, 0, 1,
                           static_cast<std::uint8_t>(od::kModeCyclicSynchronousPosition)};
  write(od::kInterpolationTimePeriod, 1, 1, period_value);
  steps[count++] = SdoStep{SdoStepKind::download_if_different, od::kInterpolationTimePeriod, 2, 1,
                           static_cast<std::uint8_t>(period_exponent)};
  for (const PdoConfiguration& pdo : pdo_configurations(layout, node)) {
    write(pdo.communication_index, 1, 4, pdo.cob_id | kPdoInvalidBit);
    if ((pdo.cob_id & kPdoInvalidBit) != 0) {
      continue;
    }
    write(pdo.communication_index, 2, 1, od::kTransmissionSynchronousEverySync);
    write(pdo.mapping_index, 0, 1, 0);
    for (std::uint8_t i = 0; i < pdo.entry_count; ++i) {
      write(pdo.mapping_index, static_cast<std::uint8_t>(i + 1), 4, pdo.entries[i]);
    }
    write(pdo.mapping_index, 0, 1, pdo.entry_count);
    write(pdo.communication_index, 1, 4, pdo.cob_id);
  }
  return count;
}

}  // namespace pkc::hal::canopen
