// tcp-carrier framing, port commands and envelopes [yarp os/AbstractCarrier.cpp, PortCommand.cpp].
#include "icv/hw/yarp/wire.hpp"

#include <charconv>
#include <stdexcept>
#include <system_error>

#include "byte_io.hpp"

namespace icv::hw::yarp {

using detail::fail;

std::string_view carrier_name(Carrier carrier) {
  switch (carrier) {
    case Carrier::tcp:
      return "tcp";
    case Carrier::fast_tcp:
      return "fast_tcp";
    case Carrier::text:
      return "text";
    case Carrier::text_ack:
      return "text_ack";
  }
  return "?";
}

void append_number(Bytes& out, std::int32_t n) {
  out.push_back('Y');
  out.push_back('A');
  detail::put_i32(out, n);
  out.push_back('R');
  out.push_back('P');
}

bool parse_number(std::span<const std::uint8_t> eight, std::int32_t& n) {
  if (eight.size() != kNumberSize || eight[0] != 'Y' || eight[1] != 'A' || eight[6] != 'R' ||
      eight[7] != 'P') {
    return false;
  }
  n = detail::read_le32(eight.data() + 2);
  return true;
}

void append_handshake(Bytes& out, Carrier carrier, std::string_view sender_name) {
  if (sender_name.size() > 1000 || sender_name.find('\0') != std::string_view::npos ||
      (carrier_is_text(carrier) && sender_name.find_first_of("\r\n") != std::string_view::npos)) {
    throw std::invalid_argument("YARP: unusable sender name '" + std::string(sender_name) + "'");
  }
  if (carrier_is_text(carrier)) {
    detail::put_text(out, carrier == Carrier::text_ack ? "CONNACK " : "CONNECT ");
    detail::put_text(out, sender_name);
    detail::put_text(out, "\r\n");
    return;
  }
  append_number(out, carrier == Carrier::tcp ? kTcpMagic : kFastTcpMagic);
  detail::put_i32(out, static_cast<std::int32_t>(sender_name.size() + 1));
  detail::put_text(out, sender_name);
  out.push_back(0);
}

void append_handshake_reply(Bytes& out, std::int32_t port) { append_number(out, port); }

void append_welcome(Bytes& out, std::string_view sender_name) {
  detail::put_text(out, "Welcome ");
  detail::put_text(out, sender_name);
  detail::put_text(out, "\r\n");
}

void append_ack(Bytes& out) { append_number(out, 0); }

namespace {
std::size_t index_size(std::size_t blocks) { return kNumberSize + 10 + 4 * (blocks + 1); }

void write_le32(std::uint8_t* p, std::int32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(static_cast<std::uint32_t>(v) >> (8 * i));
}

// The index for `lengths` at p, which has index_size(lengths.size()) bytes.
void write_index(std::uint8_t* p, std::span<const std::size_t> lengths) {
  if (lengths.size() > 255) throw std::invalid_argument("YARP: a message has at most 255 blocks");
  p[0] = 'Y';
  p[1] = 'A';
  write_le32(p + 2, kIndexNumber);
  p[6] = 'R';
  p[7] = 'P';
  p[8] = static_cast<std::uint8_t>(lengths.size());
  p[9] = 1;  // one reply length
  for (int i = 10; i < 18; ++i) p[i] = 0xff;
  std::uint8_t* q = p + 18;
  for (const std::size_t n : lengths) {
    write_le32(q, detail::wire_length(n, "message block"));
    q += 4;
  }
  write_le32(q, 0);
}
}  // namespace

void append_index(Bytes& out, std::span<const std::size_t> block_lengths) {
  const std::size_t at = out.size();
  out.resize(at + index_size(block_lengths.size()));
  write_index(out.data() + at, block_lengths);
}

void append_message(Bytes& out, std::initializer_list<std::span<const std::uint8_t>> blocks) {
  if (blocks.size() > 255) throw std::invalid_argument("YARP: a message has at most 255 blocks");
  std::size_t lengths[255];
  std::size_t n = 0;
  for (const auto& b : blocks) lengths[n++] = b.size();
  append_index(out, std::span<const std::size_t>(lengths, n));
  for (const auto& b : blocks) detail::put_bytes(out, b);
}

MessageBuilder::MessageBuilder(Bytes& out, std::size_t blocks)
    : out_(out), index_at_(out.size()), blocks_(blocks) {
  if (blocks > 255) throw std::invalid_argument("YARP: a message has at most 255 blocks");
  out_.resize(index_at_ + index_size(blocks));
  block_start_ = out_.size();
  // The lengths are kept in the index's own room until finish() writes it.
}

void MessageBuilder::end_block() {
  if (ended_ == blocks_) throw std::logic_error("YARP MessageBuilder: more blocks than announced");
  const std::size_t n = out_.size() - block_start_;
  write_le32(out_.data() + index_at_ + 18 + 4 * ended_, detail::wire_length(n, "message block"));
  ++ended_;
  block_start_ = out_.size();
}

void MessageBuilder::finish() {
  if (ended_ != blocks_) throw std::logic_error("YARP MessageBuilder: blocks not ended");
  std::size_t lengths[255];
  for (std::size_t i = 0; i < blocks_; ++i) {
    lengths[i] = static_cast<std::size_t>(detail::read_le32(out_.data() + index_at_ + 18 + 4 * i));
  }
  write_index(out_.data() + index_at_, std::span<const std::size_t>(lengths, blocks_));
}

// ---- port commands ----

PortCommand::Kind PortCommand::kind() const {
  switch (command()) {
    case 'D':
      return Kind::data;
    case 'd':
      return Kind::data_reply;
    case 'r':
      return Kind::turnaround;
    case 'q':
      return Kind::quit;
    case 'a':
      return Kind::admin;
    case '/':
      return Kind::connect;
    case '!':
      return text.size() > 1 && text[1] == '/' ? Kind::disconnect_output : Kind::other;
    case '~':
      return text.size() > 1 && text[1] == '/' ? Kind::disconnect_input : Kind::other;
    default:
      return Kind::other;
  }
}

std::string_view PortCommand::argument() const {
  switch (kind()) {
    case Kind::connect:
      return text;
    case Kind::disconnect_output:
    case Kind::disconnect_input:
      return text.substr(1);
    case Kind::data:
    case Kind::data_reply:
      return text.size() > 2 && text[1] == ' ' ? text.substr(2) : std::string_view();
    default:
      return {};
  }
}

namespace {
std::string_view skip_spaces(std::string_view s) {
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  return s;
}
}  // namespace

std::optional<Envelope> parse_envelope(std::string_view text) {
  text = skip_spaces(text);
  Envelope e;
  const char* end = text.data() + text.size();
  auto r = std::from_chars(text.data(), end, e.sequence);
  if (r.ec != std::errc() || r.ptr == end || *r.ptr != ' ') return std::nullopt;
  text = skip_spaces(text.substr(static_cast<std::size_t>(r.ptr - text.data())));
  while (!text.empty() && text.back() == ' ') text.remove_suffix(1);
  r = std::from_chars(text.data(), text.data() + text.size(), e.seconds);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size() || text.empty()) return std::nullopt;
  return e;
}

namespace {
// "<seq> <seconds>" into buf (64 bytes are plenty); returns the length.
std::size_t format_envelope_to(char* buf, std::size_t size, const Envelope& e) {
  auto r = std::to_chars(buf, buf + size, e.sequence);
  *r.ptr++ = ' ';
  r = std::to_chars(r.ptr, buf + size, e.seconds, std::chars_format::general, 15);
  return static_cast<std::size_t>(r.ptr - buf);
}
}  // namespace

std::string format_envelope(const Envelope& envelope) {
  char buf[64];
  return std::string(buf, format_envelope_to(buf, sizeof buf, envelope));
}

Payload parse_payload(std::span<const std::uint8_t> payload, const Limits& limits) {
  detail::Reader r(payload);
  const auto header = r.bytes(kPortCommandSize, "port command");
  if (header[4] != '~') fail("payload does not start with a port command ('~' missing)", 4);
  const std::int32_t len = detail::read_le32(header.data());
  Payload out;
  out.command.wire_ch = static_cast<char>(header[5]);
  if (out.command.wire_ch == '\0') {
    if (len < 1) fail("port command text of length " + std::to_string(len), 0);
    const auto size = static_cast<std::size_t>(len);
    if (size - 1 > limits.max_string) fail("port command text over the limit", 0);
    const auto text = r.bytes(size, "port command text");
    if (text[size - 1] != 0) fail("port command text without its NUL", kPortCommandSize + size - 1);
    out.command.text = std::string_view(reinterpret_cast<const char*>(text.data()), size - 1);
    if (out.command.text.find('\0') != std::string_view::npos) fail("NUL inside the port command text", 8);
  } else if (len != 0) {
    fail("port command '" + std::string(1, out.command.wire_ch) + "' with a text length " +
             std::to_string(len),
         0);
  }
  const auto kind = out.command.kind();
  if (kind == PortCommand::Kind::data || kind == PortCommand::Kind::data_reply) {
    const auto env = out.command.argument();
    if (!env.empty()) out.envelope = parse_envelope(env);
  }
  out.body_offset = r.position();
  out.body = payload.subspan(r.position());
  return out;
}

void append_command(Bytes& out, char ch) {
  if (ch == '\0') throw std::invalid_argument("YARP: a command without text needs a non-zero ch");
  detail::put_i32(out, 0);
  out.push_back('~');
  out.push_back(static_cast<std::uint8_t>(ch));
  out.push_back(0);
  out.push_back(1);
}

void append_text_command(Bytes& out, std::string_view text) {
  if (text.find('\0') != std::string_view::npos) throw std::invalid_argument("YARP: NUL in a port command");
  detail::put_i32(out, detail::wire_length(text.size() + 1, "port command"));
  out.push_back('~');
  out.push_back(0);
  out.push_back(0);
  out.push_back(1);
  detail::put_text(out, text);
  out.push_back(0);
}

void append_data_command(Bytes& out, const std::optional<Envelope>& envelope, bool reply_wanted) {
  const char ch = reply_wanted ? 'd' : 'D';
  if (!envelope) {
    append_command(out, ch);
    return;
  }
  char text[66] = {ch, ' '};  // on the stack: a sender allocates nothing per message
  const std::size_t n = 2 + format_envelope_to(text + 2, sizeof text - 2, *envelope);
  append_text_command(out, std::string_view(text, n));
}

void append_bottle_message(Bytes& out, const Bottle& bottle, const std::optional<Envelope>& envelope,
                           const TagSet& tags) {
  MessageBuilder message(out, 2);
  append_data_command(out, envelope);
  message.end_block();
  append_bottle(out, bottle, tags);
  message.end_block();
  message.finish();
}

Bytes encode_bottle_message(const Bottle& bottle, const std::optional<Envelope>& envelope,
                            const TagSet& tags) {
  Bytes out;
  append_bottle_message(out, bottle, envelope, tags);
  return out;
}

Bytes encode_command_message(char ch) {
  Bytes command;
  append_command(command, ch);
  Bytes out;
  append_message(out, {command});
  return out;
}

Bytes encode_text_command_message(std::string_view text) {
  Bytes command;
  append_text_command(command, text);
  Bytes out;
  append_message(out, {command});
  return out;
}

}  // namespace icv::hw::yarp
