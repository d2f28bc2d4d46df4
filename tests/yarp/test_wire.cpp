// Framing, handshakes, acks, port commands and envelopes; the incremental decoder on built streams.
#include <gtest/gtest.h>

#include <string>

#include "icv/hw/yarp/stream.hpp"
#include "icv/hw/yarp/wire.hpp"
#include "yarp_test_util.hpp"

namespace {

namespace y = icv::hw::yarp;
using yarp_test::Bytes;
using E = y::StreamDecoder::Event;
using Start = y::StreamDecoder::Start;
using Kind = y::PortCommand::Kind;

TEST(YarpWire, HandshakeBytesAsCaptured) {
  Bytes out;
  y::append_handshake(out, y::Carrier::tcp, "/icub/cam/tiny");
  EXPECT_EQ(out, (Bytes{0x59, 0x41, 0xe4, 0x1e, 0x00, 0x00, 0x52, 0x50, 0x0f, 0x00, 0x00, 0x00, '/', 'i',
                        'c',  'u',  'b',  '/',  'c',  'a',  'm',  '/',  't',  'i',  'n',  'y',  0x00}));
  out.clear();
  y::append_handshake(out, y::Carrier::fast_tcp, "/w");
  EXPECT_EQ(Bytes(out.begin() + 2, out.begin() + 6), (Bytes{0x64, 0x1e, 0, 0}));  // 7780
  out.clear();
  y::append_handshake_reply(out, 10010);
  EXPECT_EQ(out, (Bytes{0x59, 0x41, 0x1a, 0x27, 0x00, 0x00, 0x52, 0x50}));
  out.clear();
  y::append_ack(out);
  EXPECT_EQ(out, (Bytes{0x59, 0x41, 0, 0, 0, 0, 0x52, 0x50}));
  out.clear();
  y::append_handshake(out, y::Carrier::text_ack, "admin");
  EXPECT_EQ(out, yarp_test::bytes_of("CONNACK admin\r\n"));
  out.clear();
  y::append_welcome(out, "admin");
  EXPECT_EQ(out, yarp_test::bytes_of("Welcome admin\r\n"));
  EXPECT_THROW(y::append_handshake(out, y::Carrier::tcp, std::string("a\0b", 3)), std::invalid_argument);
  EXPECT_THROW(y::append_handshake(out, y::Carrier::text, "a\nb"), std::invalid_argument);
  std::int32_t n = 0;
  EXPECT_TRUE(y::parse_number(Bytes{'Y', 'A', 10, 0, 0, 0, 'R', 'P'}, n));
  EXPECT_EQ(n, 10);
  EXPECT_FALSE(y::parse_number(Bytes{'Y', 'B', 10, 0, 0, 0, 'R', 'P'}, n));
}

TEST(YarpWire, CommandsAndTheirMessages) {
  EXPECT_EQ(y::encode_command_message('r'),
            (Bytes{0x59, 0x41, 0x0a, 0, 0, 0, 0x52, 0x50, 1, 1, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff,
                   0xff, 8,    0,    0, 0, 0, 0,    0,    0, 0, 0,    0,    0,    0x7e, 0x72, 0,    1}));
  const Bytes q = y::encode_text_command_message("q");
  EXPECT_EQ(Bytes(q.end() - 10, q.end()), (Bytes{2, 0, 0, 0, 0x7e, 0, 0, 1, 'q', 0}));
  EXPECT_EQ(q[18], 10);  // block length

  struct Case {
    Bytes command;
    Kind kind;
    std::string argument;
  };
  auto text = [](std::string_view t) {
    Bytes b;
    y::append_text_command(b, t);
    return b;
  };
  auto ch = [](char c) {
    Bytes b;
    y::append_command(b, c);
    return b;
  };
  const Case cases[] = {{ch('D'), Kind::data, ""},
                        {ch('d'), Kind::data_reply, ""},
                        {ch('r'), Kind::turnaround, ""},
                        {ch('a'), Kind::admin, ""},
                        {text("q"), Kind::quit, ""},
                        {text("/icv/reader"), Kind::connect, "/icv/reader"},
                        {text("!/icv/reader"), Kind::disconnect_output, "/icv/reader"},
                        {text("~/icv/reader"), Kind::disconnect_input, "/icv/reader"},
                        {text("D 3 12.5"), Kind::data, "3 12.5"},
                        {text("d 3 12.5"), Kind::data_reply, "3 12.5"},
                        {text("x"), Kind::other, ""}};
  for (const Case& c : cases) {
    const y::Payload p = y::parse_payload(c.command);
    EXPECT_EQ(p.command.kind(), c.kind) << p.command.command();
    EXPECT_EQ(p.command.argument(), c.argument);
    EXPECT_TRUE(p.body.empty());
  }
  const y::Payload env = y::parse_payload(text("D 3 12.5"));
  ASSERT_TRUE(env.envelope);
  EXPECT_EQ(*env.envelope, (y::Envelope{3, 12.5}));
  EXPECT_FALSE(y::parse_payload(text("D junk")).envelope);
  Bytes scratch;
  EXPECT_THROW(y::append_command(scratch, '\0'), std::invalid_argument);
}

TEST(YarpWire, Envelopes) {
  EXPECT_EQ(y::parse_envelope("4 1797187547.21042"), (y::Envelope{4, 1797187547.21042}));
  EXPECT_EQ(y::parse_envelope(" 7   0.5 "), (y::Envelope{7, 0.5}));
  for (const char* bad : {"", "4", "4 ", "x 1.0", "4 1.0 extra", "4 1.0x", "1.5 2"}) {
    EXPECT_FALSE(y::parse_envelope(bad)) << bad;
  }
  EXPECT_EQ(y::format_envelope({0, 1797187516.92242}), "0 1797187516.92242");
  EXPECT_EQ(y::format_envelope({12, 5.0}), "12 5");
  Bytes out;
  y::append_data_command(out, y::Envelope{4, 1797187547.21042});
  EXPECT_EQ(out.size(), 8u + 21u);
  EXPECT_EQ(out[0], 21);
  EXPECT_EQ(std::string(out.begin() + 8, out.end()), std::string("D 4 1797187547.21042") + '\0');
}

TEST(YarpWire, MessageBuilderWritesTheIndexInFront) {
  Bytes out{0xaa};  // whatever the buffer held before stays
  y::MessageBuilder m(out, 2);
  y::append_command(out, 'D');
  m.end_block();
  out.insert(out.end(), {1, 2, 3});
  m.end_block();
  EXPECT_THROW(m.end_block(), std::logic_error);
  m.finish();
  Bytes expected{0xaa};
  y::append_message(expected, {Bytes{0, 0, 0, 0, '~', 'D', 0, 1}, Bytes{1, 2, 3}});
  EXPECT_EQ(out, expected);
  Bytes other;
  y::MessageBuilder unfinished(other, 1);
  EXPECT_THROW(unfinished.finish(), std::logic_error);
}

TEST(YarpStream, DecodesAWholeConversationSplitAnywhere) {
  // What a reader connecting to a camera sends, and what the camera sends back.
  Bytes client, camera;
  y::append_handshake(client, y::Carrier::tcp, "/icv/reader");
  const Bytes turn = y::encode_command_message('r');
  client.insert(client.end(), turn.begin(), turn.end());
  y::append_ack(client);
  y::append_ack(client);
  y::append_handshake_reply(camera, 10007);
  y::append_ack(camera);
  const y::Bottle b1{"one", 1}, b2{y::Bottle{2.5, -1.0}};
  y::append_bottle_message(camera, b1, y::Envelope{0, 10.0});
  y::append_bottle_message(camera, b2);
  for (std::size_t chunk = 1; chunk <= camera.size(); chunk = chunk * 2 + 1) {
    y::StreamDecoder in(Start::reply);
    const auto ev = yarp_test::decode_chunked(in, camera, static_cast<unsigned>(chunk), chunk);
    ASSERT_EQ(ev.size(), 4u);
    EXPECT_EQ(ev[0].kind, E::reply);
    EXPECT_EQ(ev[0].number, 10007);
    EXPECT_EQ(ev[1].kind, E::ack);
    const y::Payload p1 = y::parse_payload(ev[2].payload);
    EXPECT_EQ(p1.envelope, (y::Envelope{0, 10.0}));
    EXPECT_EQ(y::decode_bottle(p1.body), b1);
    EXPECT_EQ(y::decode_bottle(y::parse_payload(ev[3].payload).body), b2);
    EXPECT_TRUE(in.at_boundary());

    y::StreamDecoder out(Start::handshake);
    const auto ec = yarp_test::decode_chunked(out, client, static_cast<unsigned>(chunk), chunk);
    ASSERT_EQ(ec.size(), 4u);
    EXPECT_EQ(out.carrier(), y::Carrier::tcp);
    EXPECT_EQ(ec[0].text, "/icv/reader");
    EXPECT_EQ(y::parse_payload(ec[1].payload).command.kind(), Kind::turnaround);
    EXPECT_EQ(ec[2].kind, E::ack);
    EXPECT_EQ(ec[3].kind, E::ack);
  }
}

TEST(YarpStream, FeedStopsAfterEachEventAndKeepsItsData) {
  Bytes wire;
  y::append_bottle_message(wire, y::Bottle{1});
  y::append_bottle_message(wire, y::Bottle{2});
  y::StreamDecoder d(Start::established);
  const std::size_t first = d.feed(wire);
  EXPECT_EQ(d.event(), E::message);
  EXPECT_EQ(first, wire.size() / 2);
  EXPECT_EQ(d.block_lengths().size(), 2u);
  EXPECT_EQ(d.reply_lengths().size(), 1u);
  EXPECT_EQ(y::decode_bottle(y::parse_payload(d.payload()).body), y::Bottle{1});
  // Keep the first payload while the second is decoded.
  std::vector<std::uint8_t> kept;
  d.swap_payload(kept);
  EXPECT_EQ(d.feed(std::span(wire).subspan(first)), wire.size() - first);
  EXPECT_EQ(y::decode_bottle(y::parse_payload(kept).body), y::Bottle{1});
  EXPECT_EQ(y::decode_bottle(y::parse_payload(d.payload()).body), y::Bottle{2});
  EXPECT_EQ(d.feed({}), 0u);
  EXPECT_EQ(d.event(), E::none);
}

TEST(YarpStream, AcksWithBytesAndEmptyMessages) {
  Bytes wire;
  y::append_number(wire, 3);
  wire.insert(wire.end(), {9, 9, 9});
  y::append_index(wire, std::span<const std::size_t>());  // a message of no blocks
  y::StreamDecoder d(Start::established);
  const auto ev = yarp_test::decode_chunked(d, wire, 1, 2);
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_EQ(ev[0].kind, E::ack);
  EXPECT_EQ(ev[0].number, 3);
  EXPECT_EQ(ev[1].kind, E::message);
  EXPECT_TRUE(ev[1].payload.empty());
  EXPECT_THROW(y::parse_payload(ev[1].payload), y::ProtocolError);
}

TEST(YarpStream, TextCarrierLines) {
  Bytes wire;
  y::append_handshake(wire, y::Carrier::text, "/x");
  const Bytes lines = yarp_test::bytes_of("first\r\nsecond\n\r\n");
  wire.insert(wire.end(), lines.begin(), lines.end());
  y::StreamDecoder d(Start::handshake);
  const auto ev = yarp_test::decode_chunked(d, wire, 3, 3);
  ASSERT_EQ(ev.size(), 4u);
  EXPECT_EQ(d.carrier(), y::Carrier::text);
  EXPECT_EQ(ev[0].text, "/x");
  EXPECT_EQ(ev[1].text, "first");
  EXPECT_EQ(ev[2].text, "second");
  EXPECT_EQ(ev[3].text, "");
}

}  // namespace
