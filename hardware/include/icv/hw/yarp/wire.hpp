// The tcp carrier's bytes: handshake, message framing, acknowledgements, port commands and
// envelopes (see ../shared/docs/yarp-protocol.md) [yarp os/AbstractCarrier.cpp, impl/
// PortCommand.cpp, impl/TcpCarrier.cpp]. Builders append to a caller's buffer, so a sender that
// keeps its buffer allocates nothing per message; stream.hpp decodes the same bytes.
//
//   YARP number   'Y' 'A' <int32> 'R' 'P'
//   handshake     number(7908 tcp | 7780 fast_tcp), int32 strlen+1, sender name, NUL
//                 (text carriers: "CONNECT name\r\n", or "CONNACK name\r\n" answered "Welcome name\r\n")
//   reply         number(the receiver's TCP port)
//   message       number(10), <nblocks:u8> <nreplies:u8=1> ff x8, int32 length x (nblocks+nreplies),
//                 payload (the blocks, then the reply blocks; YARP's reply length is always 0)
//   ack           number(n) then n bytes (n = 0 in practice), sent by the receiver for tcp
//   payload       port command: int32 len, '~', ch, 0, 1; ch = 0: then len bytes of text + NUL
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "icv/hw/yarp/bottle.hpp"
#include "icv/hw/yarp/error.hpp"

namespace icv::hw::yarp {

inline constexpr std::size_t kNumberSize = 8;
inline constexpr std::int32_t kIndexNumber = 10;
inline constexpr std::int32_t kTcpMagic = 7908;      // tcp: every message acknowledged
inline constexpr std::int32_t kFastTcpMagic = 7780;  // fast_tcp: no acknowledgements
inline constexpr std::size_t kPortCommandSize = 8;

enum class Carrier { tcp, fast_tcp, text, text_ack };
std::string_view carrier_name(Carrier carrier);  // "tcp", "fast_tcp", "text", "text_ack"
inline bool carrier_acks(Carrier c) { return c == Carrier::tcp || c == Carrier::text_ack; }
inline bool carrier_is_text(Carrier c) { return c == Carrier::text || c == Carrier::text_ack; }

using Bytes = std::vector<std::uint8_t>;

// "YA <n> RP"; parse_number is false when the 8 bytes are not a YARP number.
void append_number(Bytes& out, std::int32_t n);
bool parse_number(std::span<const std::uint8_t> eight, std::int32_t& n);

// What the connecting side sends first. Throws std::invalid_argument for a name over 1000
// bytes or holding a NUL (or, for text carriers, a line break).
void append_handshake(Bytes& out, Carrier carrier, std::string_view sender_name);
// The accepting side's answer: tcp and fast_tcp its TCP port as a YARP number.
void append_handshake_reply(Bytes& out, std::int32_t port);
// text_ack's answer.
void append_welcome(Bytes& out, std::string_view sender_name);
void append_ack(Bytes& out);  // YA 00 00 00 00 RP

// The index of a message whose payload is `block_lengths` blocks (at most 255), reply length 0.
void append_index(Bytes& out, std::span<const std::size_t> block_lengths);
// Index then the blocks: a whole message. Block boundaries carry no meaning for the receiver;
// YARP writes the port command (with its envelope) as one block and, for images, the 60-byte
// header and the pixels as two more.
void append_message(Bytes& out, std::initializer_list<std::span<const std::uint8_t>> blocks);

// Builds a message in place, for senders that write their blocks straight into the buffer:
//   MessageBuilder m(out, 2); append_command(out, 'D'); m.end_block(); append_bottle(out, b);
//   m.end_block(); m.finish();
class MessageBuilder {
 public:
  MessageBuilder(Bytes& out, std::size_t blocks);  // leaves room for the index (blocks <= 255)
  void end_block();  // what was appended since the previous block (or the index) is a block
  void finish();     // writes the index; std::logic_error unless every block was ended
 private:
  Bytes& out_;
  std::size_t index_at_;
  std::size_t blocks_;
  std::size_t ended_ = 0;
  std::size_t block_start_;
};

// The port command at the start of every payload. Views into the payload it was parsed from.
struct PortCommand {
  enum class Kind {
    data,               // 'D': data, no reply wanted (also "D <envelope>")
    data_reply,         // 'd': data, a reply wanted
    turnaround,         // 'r': the other side writes on this connection from now on
    quit,               // 'q'
    admin,              // 'a': an admin Bottle follows
    connect,            // "/port": please connect to that port
    disconnect_output,  // "!/port"
    disconnect_input,   // "~/port"
    other
  };
  char wire_ch = 'D';     // the ch byte of the 8-byte header; 0 when text follows
  std::string_view text;  // wire_ch == 0: the text, without its NUL

  // The command character: wire_ch, or the text's first character.
  char command() const { return wire_ch != 0 ? wire_ch : (text.empty() ? '\0' : text[0]); }
  Kind kind() const;
  // connect/disconnect: the port name; data with an envelope: the envelope text "<seq> <time>".
  std::string_view argument() const;
};

// The timestamp a sender attaches ("D <seq> <seconds>", yarp::os::Stamp).
struct Envelope {
  std::int64_t sequence = 0;
  double seconds = 0.0;
  friend bool operator==(const Envelope&, const Envelope&) = default;
};
// "<seq> <seconds>"; nullopt when the text is not two numbers.
std::optional<Envelope> parse_envelope(std::string_view text);
// "<seq> <seconds>" with the seconds to 15 significant digits, as YARP 3.12 sends them
// ("4 1797187547.21042").
std::string format_envelope(const Envelope& envelope);

struct Payload {
  PortCommand command;
  std::optional<Envelope> envelope;    // data commands with a valid envelope
  std::span<const std::uint8_t> body;  // what follows the command: a Bottle, an image...
  std::size_t body_offset = 0;         // where body starts in the payload
};
// Splits a message payload. Throws ProtocolError when it does not start with a well-formed port
// command (no '~', a text without its NUL, a length over limits.max_string...).
Payload parse_payload(std::span<const std::uint8_t> payload, const Limits& limits = {});

// An 8-byte command without text: 'D', 'd', 'r', 'a'.
void append_command(Bytes& out, char ch);
// A ch = 0 command with its text: "q", "/port", "!/port", "D 4 1797187547.21042".
void append_text_command(Bytes& out, std::string_view text);
// 'D' (or 'd'), with the envelope as text when there is one.
void append_data_command(Bytes& out, const std::optional<Envelope>& envelope, bool reply_wanted = false);

// Whole messages: [command(+envelope)] [Bottle].
void append_bottle_message(Bytes& out, const Bottle& bottle, const std::optional<Envelope>& envelope = {},
                           const TagSet& tags = {});
Bytes encode_bottle_message(const Bottle& bottle, const std::optional<Envelope>& envelope = {},
                            const TagSet& tags = {});
Bytes encode_command_message(char ch);                     // e.g. 'r': 34 bytes
Bytes encode_text_command_message(std::string_view text);  // e.g. "q": 36 bytes

}  // namespace icv::hw::yarp
