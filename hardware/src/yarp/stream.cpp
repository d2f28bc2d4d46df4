// The incremental decoder of one direction of a connection [yarp os/AbstractCarrier.cpp:
// defaultExpectIndex, defaultExpectAck, expectSenderSpecifier; impl/TextCarrier.cpp].
#include "icv/hw/yarp/stream.hpp"

#include <algorithm>

#include "byte_io.hpp"

namespace icv::hw::yarp {

namespace {

std::string printable(std::span<const std::uint8_t> bytes) {
  static constexpr char hex[] = "0123456789abcdef";
  std::string out;
  for (const std::uint8_t b : bytes) {
    if (!out.empty()) out += ' ';
    out += hex[b >> 4];
    out += hex[b & 15];
  }
  return out;
}

bool equals(std::span<const std::uint8_t> bytes, std::string_view text) {
  return bytes.size() == text.size() &&
         std::equal(bytes.begin(), bytes.end(), text.begin(),
                    [](std::uint8_t b, char c) { return b == static_cast<std::uint8_t>(c); });
}

}  // namespace

StreamDecoder::StreamDecoder(Start start, Limits limits)
    : limits_(limits),
      state_(start == Start::handshake ? State::magic
             : start == Start::reply   ? State::reply
                                       : State::number) {
  scratch_.reserve(64);
}

void StreamDecoder::fail(const std::string& why) {
  state_ = State::broken;
  throw ProtocolError("YARP stream: " + why + " (at stream byte " + std::to_string(consumed_) + ")");
}

std::size_t StreamDecoder::feed(std::span<const std::uint8_t> bytes) {
  if (state_ == State::broken) {
    throw ProtocolError("YARP stream: the decoder failed before; close the connection");
  }
  event_ = Event::none;
  std::span<const std::uint8_t> in = bytes;
  try {
    while (event_ == Event::none && !in.empty()) step(in);
  } catch (...) {
    state_ = State::broken;
    throw;
  }
  return bytes.size() - in.size();
}

bool StreamDecoder::gather(std::span<const std::uint8_t>& in, std::size_t want) {
  const std::size_t take = std::min(want - scratch_.size(), in.size());
  scratch_.insert(scratch_.end(), in.begin(), in.begin() + static_cast<std::ptrdiff_t>(take));
  in = in.subspan(take);
  consumed_ += take;
  return scratch_.size() == want;
}

bool StreamDecoder::gather_line(std::span<const std::uint8_t>& in) {
  const auto nl = std::find(in.begin(), in.end(), std::uint8_t{'\n'});
  const bool complete = nl != in.end();
  const auto take = static_cast<std::size_t>(nl - in.begin()) + (complete ? 1 : 0);
  if (scratch_.size() + take > limits_.max_string + 2) {
    fail("text line over " + std::to_string(limits_.max_string) + " bytes");
  }
  scratch_.insert(scratch_.end(), in.begin(), in.begin() + static_cast<std::ptrdiff_t>(take));
  in = in.subspan(take);
  consumed_ += take;
  if (!complete) return false;
  std::size_t n = scratch_.size() - 1;  // without the '\n', and a '\r' before it
  if (n > 0 && scratch_[n - 1] == '\r') --n;
  line_.assign(scratch_.begin(), scratch_.begin() + static_cast<std::ptrdiff_t>(n));
  scratch_.clear();
  return true;
}

// long: one case per state of the connection's wire format; the state machine reads best whole.
void StreamDecoder::step(std::span<const std::uint8_t>& in) {
  switch (state_) {
    case State::magic: {
      if (!gather(in, kNumberSize)) return;
      std::int32_t n = 0;
      if (parse_number(scratch_, n)) {
        if (n != kTcpMagic && n != kFastTcpMagic) {
          fail("unsupported carrier (header number " + std::to_string(n) + ")");
        }
        carrier_ = n == kTcpMagic ? Carrier::tcp : Carrier::fast_tcp;
        state_ = State::name_length;
      } else if (equals(scratch_, "CONNACK ") || equals(scratch_, "CONNECT ")) {
        carrier_ = scratch_[6] == 'K' ? Carrier::text_ack : Carrier::text;
        state_ = State::text_name;
      } else {
        fail("unknown carrier header " + printable(scratch_));
      }
      scratch_.clear();
      return;
    }
    case State::name_length: {
      if (!gather(in, 4)) return;
      const std::int32_t len = detail::read_le32(scratch_.data());
      scratch_.clear();
      // The length counts the NUL.
      if (len < 1 || static_cast<std::size_t>(len) > limits_.max_name + 1) {
        fail("sender name length " + std::to_string(len) + " (limit " + std::to_string(limits_.max_name) +
             ")");
      }
      want_ = static_cast<std::size_t>(len);
      state_ = State::name;
      return;
    }
    case State::name: {
      if (!gather(in, want_)) return;
      const auto nul = std::find(scratch_.begin(), scratch_.end(), std::uint8_t{0});
      sender_.assign(scratch_.begin(), nul);
      scratch_.clear();
      state_ = State::number;
      event_ = Event::handshake;
      return;
    }
    case State::text_name:
      if (!gather_line(in)) return;
      sender_ = line_;
      state_ = State::text_line;
      event_ = Event::handshake;
      return;
    case State::reply: {
      if (!gather(in, kNumberSize)) return;
      if (equals(scratch_, "Welcome ")) {
        carrier_ = Carrier::text_ack;
        state_ = State::text_reply;
        return;  // scratch_ keeps "Welcome " as the start of the line
      }
      if (!parse_number(scratch_, number_) || number_ < 0) fail("bad handshake reply " + printable(scratch_));
      scratch_.clear();
      state_ = State::number;
      event_ = Event::reply;
      return;
    }
    case State::text_reply:
      if (!gather_line(in)) return;
      state_ = State::text_line;
      event_ = Event::reply;
      return;
    case State::number: {
      if (!gather(in, kNumberSize)) return;
      std::int32_t n = 0;
      if (!parse_number(scratch_, n)) fail("expected a message index or an ack, got " + printable(scratch_));
      scratch_.clear();
      if (n == kIndexNumber) {
        state_ = State::index;
      } else if (n < 0 || static_cast<std::size_t>(n) > limits_.max_message) {
        fail("ack announcing " + std::to_string(n) + " bytes");
      } else {
        number_ = n;
        want_ = static_cast<std::size_t>(n);
        if (n == 0) {
          event_ = Event::ack;
        } else {
          state_ = State::ack_skip;
        }
      }
      return;
    }
    case State::index: {
      if (!gather(in, 10)) return;
      nblocks_ = scratch_[0];
      nlengths_ = nblocks_ + std::size_t{scratch_[1]};
      scratch_.clear();
      state_ = State::lengths;
      if (nlengths_ == 0) {  // an empty message: complete now, not when the next bytes come
        payload_.clear();
        state_ = State::number;
        event_ = Event::message;
      }
      return;
    }
    case State::lengths: {
      if (!gather(in, 4 * nlengths_)) return;
      std::uint64_t total = 0;
      for (std::size_t i = 0; i < nlengths_; ++i) {
        lengths_[i] = detail::read_le32(scratch_.data() + 4 * i);
        if (lengths_[i] < 0) fail("negative block length " + std::to_string(lengths_[i]));
        total += static_cast<std::uint64_t>(lengths_[i]);
      }
      scratch_.clear();
      if (total > limits_.max_message) {
        fail("message of " + std::to_string(total) + " bytes over the limit " +
             std::to_string(limits_.max_message));
      }
      payload_.clear();
      want_ = static_cast<std::size_t>(total);
      state_ = State::payload;
      if (want_ == 0) {
        state_ = State::number;
        event_ = Event::message;
      }
      return;
    }
    case State::payload: {
      const std::size_t take = std::min(want_ - payload_.size(), in.size());
      payload_.insert(payload_.end(), in.begin(), in.begin() + static_cast<std::ptrdiff_t>(take));
      in = in.subspan(take);
      consumed_ += take;
      if (payload_.size() == want_) {
        state_ = State::number;
        event_ = Event::message;
      }
      return;
    }
    case State::ack_skip: {
      const std::size_t take = std::min(want_, in.size());
      in = in.subspan(take);
      consumed_ += take;
      want_ -= take;
      if (want_ == 0) {
        state_ = State::number;
        event_ = Event::ack;
      }
      return;
    }
    case State::text_line:
      if (gather_line(in)) event_ = Event::line;
      return;
    case State::broken:
      return;
  }
}

}  // namespace icv::hw::yarp
