// RealtimePacer: replays recorded timestamps against the steady clock.
#include <chrono>
#include <cmath>
#include <thread>

#include "icv/hw/source.hpp"

namespace icv::hw {

void RealtimePacer::wait(double timestamp) {
  const auto now = std::chrono::steady_clock::now();
  if (!first_timestamp_) {
    first_timestamp_ = timestamp;
    start_ = now;
    return;
  }
  const double elapsed = timestamp - *first_timestamp_;
  if (!(elapsed > 0.0) || !std::isfinite(elapsed)) return;  // earlier, equal or NaN: not delayed
  // Measured from the first call, not the previous one, so that sleep overshoot does not add up.
  const auto due = start_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                std::chrono::duration<double>(elapsed));
  if (due > now) std::this_thread::sleep_until(due);
}

}  // namespace icv::hw
