// icv::JsonValue: messages name the origin, the JSON path and what was expected.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "error_of.hpp"
#include "icv/base/json_reader.hpp"

namespace {

using icv::JsonValue;
using icv_test::error_of;
using nlohmann::json;

TEST(JsonValue, WrongTypesNameTheFileThePathAndTheKinds) {
  const json doc = json::parse(R"({"format": -1, "nodes": [{}, {}, {}, {"function": 3}], "flag": null})");
  const JsonValue root(doc, "genome.json");
  EXPECT_EQ(error_of([&] { root.require<std::string>("format"); }),
            "genome.json: format: expected a string, got a number");
  EXPECT_EQ(error_of([&] { root["nodes"][3].require<std::string>("function"); }),
            "genome.json: nodes[3].function: expected a string, got a number");
  EXPECT_EQ(error_of([&] { root.require<bool>("flag"); }),
            "genome.json: flag: expected true or false, got null");
  EXPECT_EQ(error_of([&] { root["nodes"][0].require<int>("in"); }),
            "genome.json: nodes[0]: missing field 'in'");
  EXPECT_EQ(error_of([&] { root["nodes"][9]; }), "genome.json: nodes: no element 9");
  EXPECT_EQ(error_of([&] { root["format"]["x"]; }), "genome.json: format: expected an object, got a number");
  EXPECT_EQ(error_of([&] { root["format"].size(); }), "genome.json: format: expected an array, got a number");
  const json array = json::parse("[1, 2]");
  EXPECT_EQ(error_of([&] { JsonValue(array, "m.json").require<int>("version"); }),
            "m.json: expected an object, got an array");
}

TEST(JsonValue, NumbersAreRangeChecked) {
  const json doc = json::parse(R"({"count": 1e12, "big": 1000000000000, "neg": -3, "half": 2.5,
                                   "whole": 3.0, "u": 18446744073709551615})");
  const JsonValue root(doc, "f.json");
  EXPECT_EQ(error_of([&] { root.require<int>("count"); }),
            "f.json: count: expected an integer in [-2147483648, 2147483647], got 1e+12");
  EXPECT_EQ(error_of([&] { root.require<int>("big", 1, 10000); }),
            "f.json: big: expected an integer in [1, 10000], got 1000000000000");
  EXPECT_EQ(error_of([&] { root.require<std::uint64_t>("neg"); }),
            "f.json: neg: expected an integer in [0, 18446744073709551615], got -3");
  EXPECT_EQ(error_of([&] { root.require<int>("half"); }), "f.json: half: expected an integer, got a number");
  EXPECT_EQ(root.require<int>("whole"), 3);
  EXPECT_EQ(root.require<std::uint64_t>("u"), 18446744073709551615ULL);
  EXPECT_EQ(error_of([&] { root.require<std::int64_t>("u"); }).rfind("f.json: u: expected an integer in", 0),
            0u);
  EXPECT_EQ(error_of([&] { root.require<double>("half", 0.0, 1.0); }),
            "f.json: half: expected a number in [0, 1], got 2.5");
  EXPECT_DOUBLE_EQ(root.require<double>("half"), 2.5);
  EXPECT_EQ(root.optional<int>("absent", 7), 7);
  EXPECT_EQ(error_of([&] { root.optional<int>("neg", 7, 0, 10); }),
            "f.json: neg: expected an integer in [0, 10], got -3");
}

TEST(JsonValue, ArraysCheckTheirLengthAndNameTheIndex) {
  const json doc = json::parse(R"({"in": [1, "x"], "names": ["a", 2]})");
  const JsonValue root(doc, "g.json");
  EXPECT_EQ(error_of([&] { root["in"].elements(3, 3); }),
            "g.json: in: expected an array of 3 elements, got 2");
  EXPECT_EQ(error_of([&] { root["in"].elements(0, 1); }),
            "g.json: in: expected an array of at most 1 elements, got 2");
  EXPECT_EQ(error_of([&] { root["in"][1].as<int>(); }), "g.json: in[1]: expected an integer, got a string");
  EXPECT_EQ(error_of([&] { root.require<std::vector<std::string>>("names"); }),
            "g.json: names[1]: expected a string, got a number");
}

TEST(JsonValue, OnlyRejectsUnknownFields) {
  const json doc = json::parse(R"({"a": 1, "b": 2})");
  const JsonValue root(doc, "s.json");
  EXPECT_NO_THROW(root.only({"a", "b", "c"}));
  EXPECT_EQ(error_of([&] { root.only({"a"}); }), "s.json: unknown field 'b'");
}

TEST(JsonValue, NonFiniteNumbersAreRejected) {
  json doc = {{"x", std::numeric_limits<double>::infinity()}};
  EXPECT_EQ(
      error_of([&] { JsonValue(doc, "d").require<double>("x"); }).rfind("d: x: expected a finite number", 0),
      0u);
}

}  // namespace
