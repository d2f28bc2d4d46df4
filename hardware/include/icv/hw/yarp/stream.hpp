// Incremental decoding of one direction of a YARP connection: feed bytes as they arrive, split
// anywhere, and get the handshake, the reply, messages and acks out one at a time. This is what
// the socket layer reads with; nothing here blocks or touches a socket.
//
//   StreamDecoder in(StreamDecoder::Start::handshake);  // we accepted: the peer's header comes first
//   for (std::span<const std::uint8_t> rest = received; !rest.empty();) {
//     rest = rest.subspan(in.feed(rest));
//     if (in.event() == StreamDecoder::Event::message) handle(parse_payload(in.payload()));
//   }
//
// feed() stops after each complete event, so an event's data (payload(), line(), sender()) stays
// valid until the next feed(). The payload buffer is reused: once it has grown to the largest
// message, decoding allocates nothing. swap_payload() hands it to the caller (to keep a frame
// while the next one arrives, e.g. behind an image Mat from decode_image_shared) in exchange for
// another buffer.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "icv/hw/yarp/error.hpp"
#include "icv/hw/yarp/wire.hpp"

namespace icv::hw::yarp {

class StreamDecoder {
 public:
  enum class Start {
    handshake,   // the bytes a connection's initiator sends: its carrier header, then messages/acks
    reply,       // the bytes its receiver sends back: the reply number (or "Welcome"), then acks/messages
    established  // messages and acks only (tcp, after the handshake was handled elsewhere)
  };
  enum class Event {
    none,       // more bytes needed
    handshake,  // carrier() and sender() are known
    reply,      // number(): the receiver's port (tcp); for text_ack, line() is the "Welcome" line
    message,    // payload() and block_lengths()
    ack,        // number(): the bytes the ack announced (and that were skipped), 0 in practice
    line        // text carriers: line(), without its line break
  };

  explicit StreamDecoder(Start start, Limits limits = {});

  // Consumes bytes up to the end of the next event (all of them when none completes) and returns
  // how many. Throws ProtocolError on malformed input; the decoder is then broken and every
  // further feed() throws too (the connection should be closed).
  std::size_t feed(std::span<const std::uint8_t> bytes);

  Event event() const { return event_; }  // what the last feed() completed
  Carrier carrier() const { return carrier_; }
  const std::string& sender() const { return sender_; }
  std::int32_t number() const { return number_; }
  std::span<const std::uint8_t> payload() const { return payload_; }
  std::span<const std::int32_t> block_lengths() const { return {lengths_.data(), nblocks_}; }
  // The reply lengths that followed the block lengths (YARP sends one, 0); their bytes are part of
  // payload() too, as YARP counts them in the message length.
  std::span<const std::int32_t> reply_lengths() const {
    return {lengths_.data() + nblocks_, nlengths_ - nblocks_};
  }
  std::string_view line() const { return line_; }

  // Exchanges the payload buffer with `other` (its content is discarded at the next message).
  void swap_payload(std::vector<std::uint8_t>& other) { payload_.swap(other); }
  // True between events (no partial event buffered): where a connection may end cleanly.
  bool at_boundary() const {
    return (state_ == State::number || state_ == State::text_line) && scratch_.empty();
  }
  std::size_t total_consumed() const { return consumed_; }

 private:
  enum class State {
    magic,
    name_length,
    name,
    text_name,
    reply,
    text_reply,
    number,
    index,
    lengths,
    payload,
    ack_skip,
    text_line,
    broken
  };

  // Collects `want` bytes into scratch_; true when they are all there.
  bool gather(std::span<const std::uint8_t>& in, std::size_t want);
  bool gather_line(std::span<const std::uint8_t>& in);
  void step(std::span<const std::uint8_t>& in);
  [[noreturn]] void fail(const std::string& why);

  Limits limits_;
  State state_;
  Event event_ = Event::none;
  Carrier carrier_ = Carrier::tcp;
  std::string sender_;
  std::int32_t number_ = 0;
  std::vector<std::uint8_t> payload_;
  std::array<std::int32_t, 510> lengths_{};  // up to 255 blocks + 255 reply lengths
  std::size_t nblocks_ = 0;
  std::size_t nlengths_ = 0;
  std::size_t want_ = 0;  // bytes the current state still expects (payload, ack skip, name)
  std::string line_;
  std::vector<std::uint8_t> scratch_;  // a header field being gathered (at most 2040 bytes)
  std::size_t consumed_ = 0;
};

}  // namespace icv::hw::yarp
