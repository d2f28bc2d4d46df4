// Bottle values: every tag both ways with YARP 3 and YARP 4 numbering, nesting, specialised
// lists exactly where YARP makes them, dicts, and the text form.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "icv/hw/yarp/bottle.hpp"
#include "yarp_test_util.hpp"

namespace {

namespace y = icv::hw::yarp;
using y::Type;
using y::Value;
using yarp_test::Bytes;

Bytes le32(std::int32_t v) {
  const auto u = static_cast<std::uint32_t>(v);
  return {static_cast<std::uint8_t>(u), static_cast<std::uint8_t>(u >> 8), static_cast<std::uint8_t>(u >> 16),
          static_cast<std::uint8_t>(u >> 24)};
}
Bytes cat(std::initializer_list<Bytes> parts) {
  Bytes out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

// One value of every type.
y::Bottle every_type(bool with_vocab64) {
  y::Dict dict;
  dict.entries.push_back({"width", Value(320)});
  dict.entries.push_back({"name", Value("left eye")});
  y::Bottle b{Value::int8(-5),
              Value::int16(-30000),
              Value::int32(std::numeric_limits<std::int32_t>::min()),
              Value::int64(std::int64_t{1} << 40),
              Value::vocab32("mat"),
              Value::float32(0.25f),
              Value::float64(-1e300),
              Value::string(""),
              Value::string(std::string("nul\0inside", 10)),
              Value::blob({0, 1, 254, 255}),
              Value::list(y::Bottle{}),
              Value::list(y::Bottle{1, 2, 3}),
              Value::list(y::Bottle{Value::list(y::Bottle{"deep", y::Bottle{0.5}}), "x"}),
              Value::dict(dict)};
  if (with_vocab64) b.push_back(Value::vocab64("vocab64x"));
  return b;
}

TEST(YarpBottle, EveryTypeRoundTripsWithYarp3Tags) {
  const y::Bottle b = every_type(false);
  const Bytes wire = y::encode_bottle(b);
  EXPECT_EQ(y::decode_bottle(wire), b);
  EXPECT_THROW(y::encode_bottle(y::Bottle{Value::vocab64("abcde")}), std::invalid_argument);  // no tag in 3.x
}

TEST(YarpBottle, EveryTypeRoundTripsWithYarp4Tags) {
  const y::TagSet v4 = y::TagSet::yarp4();
  const y::Bottle b = every_type(true);
  const Bytes wire = y::encode_bottle(b, v4);
  EXPECT_EQ(y::decode_bottle(wire, v4), b);
  // The renumbered tags are on the wire: float32 10, float64 20, vocab64 18.
  EXPECT_EQ(y::encode_bottle(y::Bottle{Value::float32(1.0f), "x"}, v4),
            cat({le32(256), le32(2), le32(10), le32(0x3f800000), le32(4), le32(1), {'x'}}));
  EXPECT_EQ(y::encode_bottle(y::Bottle{1.0, "x"}, v4)[8], 20);
  EXPECT_EQ(y::encode_bottle(y::Bottle{Value::vocab64("ab"), 1}, v4)[8], 18);
  // And a YARP 3 reader takes YARP 4's float32 tag (10) for a float64: the generations differ.
  EXPECT_ANY_THROW(y::decode_bottle(y::encode_bottle(y::Bottle{Value::float32(1.0f)}, v4)));
}

TEST(YarpBottle, EachPrimitiveTagAndRawSize) {
  struct Case {
    Value v;
    std::int32_t tag;
    std::size_t raw;
  };
  const Case cases[] = {
      {Value::int8(1), 32, 1},    {Value::int16(1), 64, 2},        {Value::int32(1), 1, 4},
      {Value::int64(1), 17, 8},   {Value::vocab32("a"), 9, 4},     {Value::float32(1), 128, 4},
      {Value::float64(1), 10, 8}, {Value::string("ab"), 4, 4 + 2}, {Value::blob({1, 2}), 12, 4 + 2}};
  for (const Case& c : cases) {
    // Mixed with another type so the list is not specialised: 256 2 <tag> <raw> <tag> <raw>.
    const bool is8 = c.v.type() == Type::int8;
    const Bytes wire = y::encode_bottle(y::Bottle{c.v, is8 ? Value::int16(0) : Value::int8(0)});
    ASSERT_EQ(wire.size(), 8 + 4 + c.raw + 4 + (is8 ? 2 : 1)) << y::type_name(c.v.type());
    EXPECT_EQ(Bytes(wire.begin() + 8, wire.begin() + 12), le32(c.tag)) << y::type_name(c.v.type());
    // Two of a kind: specialised to 256 + tag, the items untagged.
    const Bytes two = y::encode_bottle(y::Bottle{c.v, c.v});
    EXPECT_EQ(Bytes(two.begin(), two.begin() + 4), le32(256 + c.tag));
    EXPECT_EQ(two.size(), 8 + 2 * c.raw);
    EXPECT_EQ(y::decode_bottle(two), (y::Bottle{c.v, c.v}));
  }
}

TEST(YarpBottle, SpecialisedExactlyWhenYarpIs) {
  // All int32: 257, as the image header's parameter list (01 01 00 00).
  EXPECT_EQ(y::encode_bottle(y::Bottle{3, 32, 65544}),
            cat({le32(257), le32(3), le32(3), le32(32), le32(65544)}));
  // All float64 (joint encoders): 266.
  const Bytes floats = y::encode_bottle(y::Bottle{1.5, -2.0});
  EXPECT_EQ(Bytes(floats.begin(), floats.begin() + 4), le32(266));
  EXPECT_EQ(floats.size(), 8u + 16u);
  // Mixed int32/int64 or int32/float64: not specialised.
  EXPECT_EQ(y::encode_bottle(y::Bottle{1, Value::int64(2)})[0], 0);
  EXPECT_EQ(y::encode_bottle(y::Bottle{1, 2.0})[0], 0);
  // Empty: 256 0. A list of lists, even identical ones: never specialised (lists are not primitive).
  EXPECT_EQ(y::encode_bottle(y::Bottle{}), cat({le32(256), le32(0)}));
  EXPECT_EQ(y::encode_bottle(y::Bottle{y::Bottle{1}, y::Bottle{2}}),
            cat({le32(256), le32(2), le32(257), le32(1), le32(1), le32(257), le32(1), le32(2)}));
  // Strings: 260, each item its length and bytes.
  EXPECT_EQ(y::encode_bottle(y::Bottle{"a", "bc"}),
            cat({le32(260), le32(2), le32(1), {'a'}, le32(2), {'b', 'c'}}));
  // A nested list's own subcode is its tag in the parent: (x (1 2)) -> ... 257 2 1 2.
  EXPECT_EQ(y::encode_bottle(y::Bottle{"x", y::Bottle{1, 2}}),
            cat({le32(256), le32(2), le32(4), le32(1), {'x'}, le32(257), le32(2), le32(1), le32(2)}));
}

TEST(YarpBottle, DictIsAListOfKeyValueListsTagged768) {
  y::Dict d;
  d.entries.push_back({"a", Value(1)});
  d.entries.push_back({"b", Value("t")});
  const Bytes wire = y::encode_bottle(y::Bottle{Value::dict(d)});
  EXPECT_EQ(wire, cat({le32(256),
                       le32(1),
                       le32(768),  // one dict item
                       le32(256),
                       le32(2),  // its (key value) lists
                       le32(256),
                       le32(2),
                       le32(4),
                       le32(1),
                       {'a'},
                       le32(1),
                       le32(1),  // (a 1)
                       le32(260),
                       le32(2),
                       le32(1),
                       {'b'},
                       le32(1),
                       {'t'}}));  // (b t): strings
  const y::Bottle back = y::decode_bottle(wire);
  EXPECT_EQ(back[0].as_dict(), d);
  EXPECT_EQ(back[0].as_dict().find("a")->as_int32(), 1);
  EXPECT_EQ(back[0].as_dict().find("zz"), nullptr);
  // 512 alone (BOTTLE_TAG_DICT) reads as a dict too.
  Bytes alt = wire;
  alt[8] = 0x00;
  alt[9] = 0x02;
  EXPECT_EQ(y::decode_bottle(alt), back);
  EXPECT_EQ(y::to_text(back), "((a 1) (b t))");
}

TEST(YarpBottle, NestedListsToTheDepthLimit) {
  y::Bottle b{"leaf"};
  for (int i = 0; i < 63; ++i) b = y::Bottle{Value::list(std::move(b))};  // 64 levels
  const Bytes wire = y::encode_bottle(b);
  EXPECT_EQ(y::decode_bottle(wire), b);
  y::Bottle deeper{Value::list(b)};
  EXPECT_THROW(y::decode_bottle(y::encode_bottle(deeper)), y::ProtocolError);
  EXPECT_EQ(y::decode_bottle(y::encode_bottle(deeper), {}, {.max_depth = 65}), deeper);
}

TEST(YarpBottle, ValueAccessAndComparison) {
  const Value v = 42;
  EXPECT_EQ(v.type(), Type::int32);
  EXPECT_EQ(v.to_integer(), 42);
  EXPECT_EQ(v.to_number(), 42.0);
  EXPECT_THROW(static_cast<void>(v.as_string()), std::logic_error);
  EXPECT_EQ(Value(1.5).type(), Type::float64);
  EXPECT_EQ(Value("s").type(), Type::string);
  EXPECT_NE(Value::int32(1), Value::int64(1));
  EXPECT_EQ(Value::float64(std::nan("")), Value::float64(std::nan("")));  // bitwise
  EXPECT_NE(Value::float64(0.0), Value::float64(-0.0));
  EXPECT_EQ(y::vocab32("mat"), 0x0074616du);
  EXPECT_EQ(y::vocab_text(y::vocab32("mo16")), "mo16");
  EXPECT_THROW(y::vocab32("toolong"), std::invalid_argument);
  EXPECT_EQ(y::Bottle({1, 2}).at(1).as_int32(), 2);
  EXPECT_THROW(static_cast<void>(y::Bottle{}.at(0)), std::out_of_range);
}

TEST(YarpBottleText, PrintsLikeBottleToString) {
  const y::TextOptions shortest{.floats = y::TextOptions::Floats::shortest};
  EXPECT_EQ(y::to_text(y::Bottle{"cup", 0.93, 10, 20, 50, 80}, shortest), "cup 0.93 10 20 50 80");
  EXPECT_EQ(y::to_text(y::Bottle{1.0, 100000.0, 1e21, -0.0}, shortest), "1.0 100000.0 1e+21 -0.0");
  EXPECT_EQ(y::to_text(y::Bottle{1.0, 0.1, 1e21}), "1.0 0.100000000000000005551 1e+21");
  EXPECT_EQ(y::to_text(y::Bottle{Value::float32(0.1f)}), "0.100000001490116119385");
  EXPECT_EQ(y::to_text(y::Bottle{Value::float32(0.1f)}, shortest), "0.1");
  EXPECT_EQ(y::to_text(y::Bottle{std::numeric_limits<double>::infinity(), std::nan("")}), "inf nan");
  // Quoted only when needed, with YARP's escapes.
  EXPECT_EQ(y::to_text(y::Bottle{"a_b", "x1.-", "1x", "/icub/cam", "", "true", "two words", "q\"\\\n\r"}),
            "a_b x1.- \"1x\" \"/icub/cam\" \"\" \"true\" \"two words\" \"q\\\"\\\\\\n\\r\"");
  EXPECT_EQ(y::to_text(y::Bottle{Value::vocab32("mat"), Value::vocab32_code(0), Value::vocab32_code('1')}),
            "[mat] false true");
  EXPECT_EQ(y::to_text(y::Bottle{Value::blob({0, 7, 255}), y::Bottle{}, y::Bottle{y::Bottle{1}}}),
            "{0 7 255} () ((1))");
  EXPECT_EQ(y::to_text(Value::int64(-(std::int64_t{1} << 40))), "-1099511627776");
}

TEST(YarpBottleText, ParsesLikeBottleFromString) {
  const y::Bottle b = y::parse_text("(cup 0.93 10 20 50 80) (ball 0.5 100 60 32 32)");
  EXPECT_EQ(b, (y::Bottle{y::Bottle{"cup", 0.93, 10, 20, 50, 80}, y::Bottle{"ball", 0.5, 100, 60, 32, 32}}));
  const y::Bottle t = y::parse_text(
      " 5,-7  +3 3000000000 1e3 .5 -2.5e-3 inf -inf nan 0x1F \"quoted \\\"x\\\" \\n\" [add] {1 2 255} "
      "true false null word /port 1.2.3 - ");
  ASSERT_EQ(t.size(), 21u);
  EXPECT_EQ(t[0], Value(5));
  EXPECT_EQ(t[1], Value(-7));
  EXPECT_EQ(t[2], Value(3));
  EXPECT_EQ(t[3], Value::int64(3000000000));
  EXPECT_EQ(t[4], Value(1000.0));
  EXPECT_EQ(t[5], Value(0.5));
  EXPECT_EQ(t[6], Value(-2.5e-3));
  EXPECT_EQ(t[7].as_float64(), std::numeric_limits<double>::infinity());
  EXPECT_EQ(t[8].as_float64(), -std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(t[9].as_float64()));
  EXPECT_EQ(t[10], Value(31));
  EXPECT_EQ(t[11], Value("quoted \"x\" \n"));
  EXPECT_EQ(t[12], Value::vocab32("add"));
  EXPECT_EQ(t[13], Value::blob({1, 2, 255}));
  EXPECT_EQ(t[14], Value::vocab32_code('1'));
  EXPECT_EQ(t[15], Value::vocab32_code(0));
  EXPECT_EQ(t[16], Value::vocab32("null"));
  EXPECT_EQ(t[17], Value("word"));
  EXPECT_EQ(t[18], Value("/port"));
  EXPECT_EQ(t[19], Value("1.2.3"));
  EXPECT_EQ(t[20], Value("-"));
  EXPECT_TRUE(y::parse_text("").empty());
  EXPECT_EQ(y::parse_text("()"), (y::Bottle{y::Bottle{}}));
}

TEST(YarpBottleText, RoundTrips) {
  for (const char* text : {"(cup 0.900000000000000022204 10 20 50 80)", "a \"b c\" (1 (2 (3 [xyz]))) {9 8}",
                           "((name teabox) (left (1.5 2.0 30 40 1200)) (stamp 1797187547.21041989326))",
                           "\"\" \"1x\" -3 2147483648 true false", ""}) {
    EXPECT_EQ(y::to_text(y::parse_text(text)), text);
  }
  // Values that have a text form read back equal (float64 in both float styles).
  const y::Bottle b{"cup",
                    0.1,
                    1e-300,
                    -12345.678,
                    7,
                    Value::int64(-(std::int64_t{1} << 50)),
                    Value::vocab32("rgb"),
                    Value::blob({1, 2}),
                    y::Bottle{"nested \"q\"", y::Bottle{}},
                    "/a/b"};
  EXPECT_EQ(y::parse_text(y::to_text(b)), b);
  EXPECT_EQ(y::parse_text(y::to_text(b, {.floats = y::TextOptions::Floats::shortest})), b);
}

TEST(YarpBottleText, MalformedTextThrows) {
  for (const char* bad : {"(", "(a (b)", ")", "a)", "\"open", "[abc", "{1 2", "{300}", "{x}",
                          "[toolongvocab]", "\"ends with \\"}) {
    EXPECT_THROW(y::parse_text(bad), y::ProtocolError) << bad;
  }
  EXPECT_THROW(y::parse_text(std::string(65, '(') + std::string(65, ')')), y::ProtocolError);
  EXPECT_NO_THROW(y::parse_text(std::string(63, '(') + std::string(63, ')')));
  EXPECT_THROW(y::parse_text("1 2 3 4", {.max_list_items = 3}), y::ProtocolError);
  EXPECT_THROW(y::parse_text("\"abcdef\"", {.max_string = 5}), y::ProtocolError);
}

}  // namespace
