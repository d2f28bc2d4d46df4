// RealtimePacer: replays recorded timestamps against the steady clock.
#include <chrono>
#include <cmath>
#include <thread>

#include "icv/hw/source.hpp"

namespace icv::hw {

std::optional<RealtimePacer::Clock::time_point> RealtimePacer::due(double timestamp, Clock::time_point now) {
  if (!first_timestamp_) {
    first_timestamp_ = timestamp;
    start_ = now;
    return std::nullopt;
  }
  const double elapsed = timestamp - *first_timestamp_;
  if (!(elapsed > 0.0) || !std::isfinite(elapsed)) return std::nullopt;  // earlier, equal or NaN
  // Measured from the first call, not the previous one, so that sleep overshoot does not add up.
  return start_ + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(elapsed));
}

void RealtimePacer::wait(double timestamp) {
  // A frame due in the past (late already) is not delayed: sleep_until returns at once.
  if (const auto until = due(timestamp, Clock::now())) std::this_thread::sleep_until(*until);
}

}  // namespace icv::hw
