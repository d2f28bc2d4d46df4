// Encoder recordings: read back what the dataDumper writer wrote, looked up by nearest time or
// interpolated between the readings either side.
#include <gtest/gtest.h>

#include "hw_test_util.hpp"
#include "icv/hw/encoders.hpp"

namespace {

using icv::hw::DataDumperWriter;
using icv::hw::EncoderLog;

TEST(EncoderLog, ReadsTheWritersLinesAndFindsTheNearestReading) {
  hw_test::TempDir dir;
  {
    DataDumperWriter w(dir / "head", DataDumperWriter::Type::Bottle, "/icub/head/state:o");
    for (int i = 0; i < 5; ++i) {
      w.write_bottle(i, 10.0 + 0.1 * i, 10.05 + 0.1 * i,
                     std::to_string(-i) + " 0.5 0 " + std::to_string(i * 2) + " 1 2");
    }
  }
  const EncoderLog log = EncoderLog::read(dir / "head");
  EXPECT_EQ(log.size(), 5u);
  EXPECT_EQ(log.width(), 6u);
  const auto* r = log.nearest(10.21, 0.05);
  ASSERT_NE(r, nullptr);
  EXPECT_DOUBLE_EQ(r->timestamp, 10.2) << "the tx column, not rx";
  EXPECT_EQ(r->values, (std::vector<double>{-2, 0.5, 0, 4, 1, 2}));
  EXPECT_EQ(log.nearest(10.26, 0.01), nullptr) << "halfway between readings, beyond the tolerance";
  EXPECT_DOUBLE_EQ(log.nearest(0.0, 100.0)->timestamp, 10.0);
  EXPECT_DOUBLE_EQ(log.nearest(99.0, 100.0)->timestamp, 10.4);
}

// A frame between two readings: linear sync gives the joints at its instant and their speed;
// nearest gives the nearer reading's; readings beyond the tolerance take no part.
TEST(EncoderLog, SamplesInterpolateBetweenTheReadingsEitherSide) {
  using icv::hw::EncoderSync;
  using icv::hw::sample_encoders;
  const EncoderLog log({{1.00, {0.0, 10.0}}, {1.01, {1.0, 10.0}}, {1.02, {3.0, 9.0}}, {2.00, {5.0, 5.0}}});
  auto s = sample_encoders(log, 1.004, 0.05, EncoderSync::linear);
  ASSERT_TRUE(s);
  EXPECT_TRUE(s->interpolated);
  EXPECT_NEAR(s->values[0], 0.4, 1e-9);
  EXPECT_NEAR(s->values[1], 10.0, 1e-9);
  ASSERT_EQ(s->rate.size(), 2u);
  EXPECT_NEAR(s->rate[0], 100.0, 1e-6) << "1 degree in 10 ms";
  EXPECT_NEAR(s->rate[1], 0.0, 1e-9);

  s = sample_encoders(log, 1.004, 0.05, EncoderSync::nearest);
  ASSERT_TRUE(s);
  EXPECT_FALSE(s->interpolated);
  EXPECT_EQ(s->values, (std::vector<double>{0.0, 10.0}));
  EXPECT_NEAR(s->rate[0], 100.0, 1e-6) << "the speed is known either way";
  EXPECT_EQ(sample_encoders(log, 1.007, 0.05, EncoderSync::nearest)->values,
            (std::vector<double>{1.0, 10.0}));

  s = sample_encoders(log, 1.01, 0.05, EncoderSync::linear);  // on a reading
  EXPECT_NEAR(s->values[0], 1.0, 1e-12);
  EXPECT_NEAR(s->rate[0], 200.0, 1e-6) << "the interval that starts at the reading";

  // 1.03: the reading after (2.00) is beyond the tolerance: the one before, and the speed from the
  // two before (a live port's newest frame has no reading after it yet).
  s = sample_encoders(log, 1.03, 0.05, EncoderSync::linear);
  ASSERT_TRUE(s);
  EXPECT_FALSE(s->interpolated);
  EXPECT_EQ(s->values, (std::vector<double>{3.0, 9.0}));
  ASSERT_EQ(s->rate.size(), 2u);
  EXPECT_NEAR(s->rate[1], -100.0, 1e-6);
  s = sample_encoders(log, 1.03, 0.015, EncoderSync::linear);
  ASSERT_TRUE(s);
  EXPECT_TRUE(s->rate.empty()) << "one reading within 15 ms: the speed is unknown";
  EXPECT_EQ(log.around(1.01, 2).size(), 4u);
  EXPECT_EQ(log.around(1.01, 2).front().timestamp, 1.00);
  EXPECT_EQ(log.around(0.5, 2).size(), 2u);
  EXPECT_FALSE(sample_encoders(log, 1.5, 0.05, EncoderSync::linear)) << "no reading within 50 ms";
  s = sample_encoders(log, 0.99, 0.05, EncoderSync::linear);
  EXPECT_EQ(s->values, (std::vector<double>{0.0, 10.0})) << "before the first reading";
  EXPECT_NEAR(s->rate[0], 100.0, 1e-6) << "the two after it";
  EXPECT_EQ(icv::hw::parse_encoder_sync("linear"), EncoderSync::linear);
  EXPECT_THROW(icv::hw::parse_encoder_sync("cubic"), std::invalid_argument);
}

TEST(EncoderLog, NestedListsAndOneTimeColumn) {
  hw_test::TempDir dir;
  std::filesystem::create_directories(dir / "e");
  hw_test::write_text(dir / "e/info.log", "Type: Bottle;\nStamp: rx;\n");
  hw_test::write_text(dir / "e/data.log", "1 5.0 (1 2 3)\n2 6.0 (4 5 6)\n");
  const EncoderLog log = EncoderLog::read(dir / "e");
  ASSERT_EQ(log.size(), 2u);
  EXPECT_EQ(log.nearest(6.0, 0.0)->values, (std::vector<double>{4, 5, 6}));
}

TEST(EncoderLog, MalformedRecordingsNameTheFileAndLine) {
  hw_test::TempDir dir;
  std::filesystem::create_directories(dir / "e");
  hw_test::write_text(dir / "e/info.log", "Type: Bottle;\nStamp: tx+rx;\n");
  const auto message = [&](const std::string& data) {
    hw_test::write_text(dir / "e/data.log", data);
    try {
      EncoderLog::read(dir / "e");
    } catch (const icv::hw::SourceError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("0 1.0 1.1 1 2 3\n1 2.0 2.1 1 2\n").find("data.log:2"), std::string::npos);
  EXPECT_NE(message("0 1.0 1.1 1 x 3\n").find("'x' is not a number"), std::string::npos);
  EXPECT_NE(message("0 1.0\n").find("too few columns"), std::string::npos);
  EXPECT_NE(message("0 1.0 1.1 nan 1 2\n").find("not a number"), std::string::npos);
  EXPECT_NE(message("").find("no readings"), std::string::npos);
  hw_test::write_text(dir / "e/info.log", "Type: Image;\nStamp: tx+rx;\n");
  EXPECT_NE(message("0 1.0 1.1 1 2 3\n").find("not a Bottle recording"), std::string::npos);
  EXPECT_THROW(EncoderLog::read(dir / "missing"), icv::hw::SourceError);
}

}  // namespace
