// StereoPairer: pairs two sources by delivered-frame index or by nearest timestamp (a merge).
#include <cmath>
#include <utility>

#include "icv/hw/source.hpp"

namespace icv::hw {
namespace {

StereoResult skipped(const char* eye, const ReadResult& r) {
  StereoResult s;
  s.kind = StereoResult::Kind::Skipped;
  s.reason = std::string(eye) + ": " + r.reason;
  return s;
}

}  // namespace

StereoPairer::StereoPairer(std::unique_ptr<FrameSource> left, std::unique_ptr<FrameSource> right,
                           StereoOptions options)
    : left_(std::move(left)), right_(std::move(right)), options_(options) {}

StereoResult StereoPairer::next() {
  // Fills a side's pending frame; a skipped frame is handed on to the caller at once.
  const auto fill = [](FrameSource& source, std::optional<Frame>& pending, bool& done,
                       const char* eye) -> std::optional<StereoResult> {
    if (pending || done) return std::nullopt;
    ReadResult r = source.next();
    switch (r.kind) {
      case ReadResult::Kind::Frame:
        pending = std::move(r.frame);
        return std::nullopt;
      case ReadResult::Kind::Skipped:
        return skipped(eye, r);
      case ReadResult::Kind::End:
        done = true;
        return std::nullopt;
    }
    return std::nullopt;
  };

  for (;;) {
    if (auto s = fill(*left_, pending_left_, left_done_, "left")) return *s;
    if (auto s = fill(*right_, pending_right_, right_done_, "right")) return *s;

    if (pending_left_ && pending_right_) {
      const double dt = pending_left_->timestamp - pending_right_->timestamp;
      if (options_.mode == StereoOptions::Mode::Index || std::abs(dt) <= options_.tolerance) {
        StereoResult s;
        s.kind = StereoResult::Kind::Pair;
        s.pair.left = std::move(*pending_left_);
        s.pair.right = std::move(*pending_right_);
        pending_left_.reset();
        pending_right_.reset();
        return s;
      }
      // The older frame can no longer find a partner: the other side only gets later.
      if (dt < 0) {
        pending_left_.reset();
        ++unmatched_left_;
      } else {
        pending_right_.reset();
        ++unmatched_right_;
      }
      continue;
    }

    // One side (at least) has ended: what the other still holds has no partner.
    if (pending_left_) {
      pending_left_.reset();
      ++unmatched_left_;
    }
    if (pending_right_) {
      pending_right_.reset();
      ++unmatched_right_;
    }
    // A live source never ends, so its rest cannot be counted: stop with its partner.
    if (left_done_ && !right_done_ && right_->info().live) right_done_ = true;
    if (right_done_ && !left_done_ && left_->info().live) left_done_ = true;
    if (left_done_ && right_done_) return {};
  }
}

}  // namespace icv::hw
