// datadumper:PATH on real yarpdatadumper recordings and broken ones, and DataDumperWriter round trips.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "hw_test_util.hpp"
#include "icv/hw/source.hpp"

namespace {

using icv::hw::ReadResult;
using icv::hw::SourceError;
using Kind = icv::hw::ReadResult::Kind;

constexpr const char* kSample = "datasets/yarp-datadumper-sample";

std::vector<ReadResult> read_all(icv::hw::FrameSource& source) {
  std::vector<ReadResult> out;
  for (ReadResult r = source.next(); r.kind != Kind::End; r = source.next()) out.push_back(std::move(r));
  return out;
}

std::vector<std::string> lines_of(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// The message of the SourceError that opening `spec` throws ("" when it does not throw).
std::string open_error(const std::string& spec) {
  try {
    icv::hw::open_source(spec);
  } catch (const SourceError& e) {
    return e.what();
  }
  return {};
}

void make_recording(const std::filesystem::path& dir, const std::string& info, const std::string& data) {
  std::filesystem::create_directories(dir);
  hw_test::write_text(dir / "info.log", info);
  hw_test::write_text(dir / "data.log", data);
}

TEST(DataDumperReader, ReadsTheRealPpmRecordingWithTxRxStamps) {
  HW_REQUIRE_SHARED(root, kSample);
  const auto dir = root / "icub_cam_left";
  auto source = icv::hw::open_source("datadumper:" + dir.string());
  EXPECT_EQ(source->info().kind, "datadumper");
  EXPECT_FALSE(source->info().live);
  EXPECT_EQ(source->info().frame_count, 6);
  EXPECT_NEAR(source->info().nominal_fps, 10.0, 1e-4);  // 5 intervals over 0.5 s

  const double tx[] = {1797187644.542420, 1797187644.642420, 1797187644.742420,
                       1797187644.842420, 1797187644.942420, 1797187645.042420};
  const auto results = read_all(*source);
  ASSERT_EQ(results.size(), 6u);
  for (int i = 0; i < 6; ++i) {
    const ReadResult& r = results[static_cast<std::size_t>(i)];
    ASSERT_EQ(r.kind, Kind::Frame) << r.reason;
    char name[16];
    std::snprintf(name, sizeof name, "%08d.ppm", i);
    EXPECT_EQ(r.frame.sequence, i);
    EXPECT_EQ(r.frame.index, i);
    EXPECT_NEAR(r.frame.timestamp, tx[i], 1e-6);  // tx, the first time column, not rx
    EXPECT_EQ(r.frame.origin, (dir / name).string());
    EXPECT_EQ(r.frame.image.size(), cv::Size(160, 120));
    EXPECT_EQ(r.frame.image.type(), CV_8UC3);
    EXPECT_TRUE(hw_test::same_pixels(r.frame.image, cv::imread((dir / name).string())));
  }
  // Frames 0 and 3 are byte-identical files (PROVENANCE sha256), the others differ.
  EXPECT_TRUE(hw_test::same_pixels(results[0].frame.image, results[3].frame.image));
  EXPECT_FALSE(hw_test::same_pixels(results[0].frame.image, results[1].frame.image));
}

TEST(DataDumperReader, ReadsTheRealPngRecordingWithOneTimeColumn) {
  HW_REQUIRE_SHARED(root, kSample);
  const auto dir = root / "icub_cam_left_png";
  auto source = icv::hw::open_source("datadumper:" + dir.string());
  EXPECT_EQ(source->info().frame_count, 6);
  EXPECT_NEAR(source->info().nominal_fps, 10.0, 1e-4);
  const auto results = read_all(*source);
  ASSERT_EQ(results.size(), 6u);
  for (int i = 0; i < 6; ++i) {
    const ReadResult& r = results[static_cast<std::size_t>(i)];
    ASSERT_EQ(r.kind, Kind::Frame) << r.reason;
    char name[16];
    std::snprintf(name, sizeof name, "%08d.png", i);
    EXPECT_EQ(r.frame.sequence, i + 1);  // the sender's counter, not the file number
    EXPECT_NEAR(r.frame.timestamp, 1797187644.642420 + 0.1 * i, 1e-6);
    EXPECT_TRUE(hw_test::same_pixels(r.frame.image, cv::imread((dir / name).string())));
  }
}

TEST(DataDumperReader, BottleRecordingIsAnError) {
  HW_REQUIRE_SHARED(root, kSample);
  const std::string message = open_error("datadumper:" + (root / "icv_detections").string());
  EXPECT_NE(message.find("holds Bottles, not images"), std::string::npos) << message;
}

TEST(DataDumperReader, MissingLogsAndFoldersAreErrors) {
  hw_test::TempDir tmp;
  EXPECT_NE(open_error("datadumper:" + (tmp / "absent").string()).find("no such folder"), std::string::npos);

  std::filesystem::create_directory(tmp / "no_info");
  hw_test::write_text(tmp / "no_info" / "data.log", "0 1.0 2.0 00000000.ppm [rgb]\n");
  std::string m = open_error("datadumper:" + (tmp / "no_info").string());
  EXPECT_NE(m.find("info.log"), std::string::npos) << m;

  std::filesystem::create_directory(tmp / "no_data");
  hw_test::write_text(tmp / "no_data" / "info.log", "Type: Image;\nStamp: tx+rx;\n");
  m = open_error("datadumper:" + (tmp / "no_data").string());
  EXPECT_NE(m.find("data.log"), std::string::npos) << m;

  make_recording(tmp / "depth", "Type: Depth;\nStamp: tx+rx;\n", "0 1.0 2.0 00000000.float\n");
  m = open_error("datadumper:" + (tmp / "depth").string());
  EXPECT_NE(m.find("holds Depth, not images"), std::string::npos) << m;

  make_recording(tmp / "garbage", "hello\n", "0 1.0 2.0 00000000.ppm\n");
  m = open_error("datadumper:" + (tmp / "garbage").string());
  EXPECT_NE(m.find("info.log line 1"), std::string::npos) << m;

  make_recording(tmp / "empty", "Type: Image;\nStamp: tx+rx;\n", "\n");
  m = open_error("datadumper:" + (tmp / "empty").string());
  EXPECT_NE(m.find("lists no frames"), std::string::npos) << m;
}

TEST(DataDumperReader, MalformedDataLogNamesFileAndLine) {
  hw_test::TempDir tmp;
  const std::string info = "Type: Image;\nStamp: tx+rx;\n";
  make_recording(
      tmp / "a", info,
      "0 1.0 1.1 00000000.ppm [rgb]\n1 1.1 1.2 00000001.ppm [rgb]\n2 1.2 oops 00000002.ppm [rgb]\n");
  std::string m = open_error("datadumper:" + (tmp / "a").string());
  EXPECT_NE(m.find((tmp / "a" / "data.log").string() + " line 3"), std::string::npos) << m;
  EXPECT_NE(m.find("'oops' is not a number"), std::string::npos) << m;

  // tx+rx promises two time columns before the file: three tokens are too few.
  make_recording(tmp / "b", info, "0 1.0 1.1 00000000.ppm [rgb]\n1 1.1 00000001.ppm\n");
  m = open_error("datadumper:" + (tmp / "b").string());
  EXPECT_NE(m.find("data.log line 2"), std::string::npos) << m;

  make_recording(tmp / "c", info, "x 1.0 1.1 00000000.ppm [rgb]\n");
  m = open_error("datadumper:" + (tmp / "c").string());
  EXPECT_NE(m.find("data.log line 1: sequence 'x' is not an integer"), std::string::npos) << m;

  make_recording(tmp / "d", "Type: Image;\nStamp: tx;\n", "0 nan 00000000.ppm\n");
  m = open_error("datadumper:" + (tmp / "d").string());
  EXPECT_NE(m.find("data.log line 1"), std::string::npos) << m;
}

TEST(DataDumperReader, MissingAndCorruptFramesAreSkipped) {
  hw_test::TempDir tmp;
  const cv::Mat a = hw_test::pattern({24, 16}, CV_8UC3, 7), b = hw_test::pattern({24, 16}, CV_8UC3, 8);
  const auto dir = tmp / "rec";
  make_recording(dir, "Type: Image;\nStamp: tx;\n",
                 "7 10.5 00000000.ppm [rgb]\n8 10.6 00000001.ppm [rgb]\n\n9 10.7 00000002.ppm [rgb]\n"
                 "10 10.8 00000003.ppm [rgb]\n");
  ASSERT_TRUE(cv::imwrite((dir / "00000000.ppm").string(), a));
  // 00000001.ppm missing; 00000002.ppm cut short.
  std::vector<uchar> ppm;
  ASSERT_TRUE(cv::imencode(".ppm", b, ppm));
  ppm.resize(ppm.size() / 2);
  hw_test::write_text(dir / "00000002.ppm", std::string(ppm.begin(), ppm.end()));
  ASSERT_TRUE(cv::imwrite((dir / "00000003.ppm").string(), b));

  auto source = icv::hw::open_source("datadumper:" + dir.string());
  const auto results = read_all(*source);
  ASSERT_EQ(results.size(), 4u);
  EXPECT_EQ(results[0].kind, Kind::Frame);
  EXPECT_TRUE(hw_test::same_pixels(results[0].frame.image, a));
  EXPECT_EQ(results[0].frame.sequence, 7);
  EXPECT_DOUBLE_EQ(results[0].frame.timestamp, 10.5);

  ASSERT_EQ(results[1].kind, Kind::Skipped);
  EXPECT_NE(results[1].reason.find("00000001.ppm: missing file (data.log line 2)"), std::string::npos)
      << results[1].reason;
  EXPECT_EQ(results[1].frame.index, 1);
  EXPECT_DOUBLE_EQ(results[1].frame.timestamp, 10.6);

  ASSERT_EQ(results[2].kind, Kind::Skipped);
  EXPECT_NE(results[2].reason.find("00000002.ppm: cannot decode image (data.log line 4)"), std::string::npos)
      << results[2].reason;

  ASSERT_EQ(results[3].kind, Kind::Frame);
  EXPECT_EQ(results[3].frame.index, 3);
  EXPECT_EQ(results[3].frame.sequence, 10);
  EXPECT_TRUE(hw_test::same_pixels(results[3].frame.image, b));
}

TEST(DataDumperReader, InfersTimeColumnsWithoutAStampLine) {
  hw_test::TempDir tmp;
  const auto dir = tmp / "old";
  make_recording(dir, "Type: Image;\n[1.0] /cam [connected]\n", "3 20.25 20.5 00000000.ppm [rgb]\n");
  ASSERT_TRUE(cv::imwrite((dir / "00000000.ppm").string(), hw_test::pattern({8, 8}, CV_8UC3, 1)));
  auto r = icv::hw::open_source("datadumper:" + dir.string())->next();
  ASSERT_EQ(r.kind, Kind::Frame) << r.reason;
  EXPECT_DOUBLE_EQ(r.frame.timestamp, 20.25);
  EXPECT_EQ(r.frame.sequence, 3);
}

TEST(DataDumperReader, AcceptsTheJpgVariant) {
  hw_test::TempDir tmp;
  const auto dir = tmp / "jpg";
  make_recording(dir, "Type: Image:jpg;\nStamp: rx;\n",
                 "41 3.5 00000000.jpg [rgb]\n42 3.75 00000001.jpg [rgb]\n");
  ASSERT_TRUE(cv::imwrite((dir / "00000000.jpg").string(), hw_test::pattern({16, 16}, CV_8UC3, 1)));
  ASSERT_TRUE(cv::imwrite((dir / "00000001.jpg").string(), hw_test::pattern({16, 16}, CV_8UC3, 2)));
  auto source = icv::hw::open_source("datadumper:" + dir.string());
  EXPECT_NEAR(source->info().nominal_fps, 4.0, 1e-9);
  const auto results = read_all(*source);
  ASSERT_EQ(results.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    const auto& r = results[static_cast<std::size_t>(i)];
    ASSERT_EQ(r.kind, Kind::Frame) << r.reason;
    EXPECT_EQ(r.frame.sequence, 41 + i);
    const std::string name = i == 0 ? "00000000.jpg" : "00000001.jpg";
    EXPECT_TRUE(hw_test::same_pixels(r.frame.image, cv::imread((dir / name).string())));
  }
}

TEST(DataDumperWriter, ColourRoundTripIsExact) {
  hw_test::TempDir tmp;
  const auto dir = tmp / "rec";
  std::vector<cv::Mat> images;
  {
    icv::hw::DataDumperWriter writer(dir, icv::hw::DataDumperWriter::Type::Image, "/icub/cam/left");
    for (int i = 0; i < 5; ++i) {
      images.push_back(hw_test::pattern({40, 30}, CV_8UC3, 100 + static_cast<std::uint64_t>(i)));
      writer.write_image(10 + i, 1797187644.123456 + 0.033333 * i, 1797187644.223457 + 0.033333 * i,
                         images.back());
    }
  }  // the destructor closes
  const auto data = lines_of(dir / "data.log");
  ASSERT_EQ(data.size(), 5u);
  EXPECT_EQ(data[0], "10 1797187644.123456 1797187644.223457 00000000.ppm [rgb]");
  EXPECT_EQ(data[4], "14 1797187644.256788 1797187644.356789 00000004.ppm [rgb]");
  const auto info = lines_of(dir / "info.log");
  ASSERT_EQ(info.size(), 4u);
  EXPECT_EQ(info[0], "Type: Image;");
  EXPECT_EQ(info[1], "Stamp: tx+rx;");
  EXPECT_NE(info[2].find("] /icub/cam/left [connected]"), std::string::npos) << info[2];
  EXPECT_EQ(info[2].front(), '[');
  EXPECT_NE(info[3].find("] /icub/cam/left [disconnected]"), std::string::npos) << info[3];
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    EXPECT_EQ(entry.path().string().find(".tmp"), std::string::npos) << "leftover " << entry.path();
  }

  auto source = icv::hw::open_source("datadumper:" + dir.string());
  const auto results = read_all(*source);
  ASSERT_EQ(results.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    const ReadResult& r = results[static_cast<std::size_t>(i)];
    ASSERT_EQ(r.kind, Kind::Frame) << r.reason;
    EXPECT_EQ(r.frame.sequence, 10 + i);
    EXPECT_NEAR(r.frame.timestamp, 1797187644.123456 + 0.033333 * i, 1e-6);
    EXPECT_TRUE(hw_test::same_pixels(r.frame.image, images[static_cast<std::size_t>(i)])) << i;
  }
}

TEST(DataDumperWriter, GreyRoundTripIsExactAndCloseWritesOneDisconnect) {
  hw_test::TempDir tmp;
  const auto dir = tmp / "grey";
  const cv::Mat a = hw_test::pattern({33, 17}, CV_8UC1, 1), b = hw_test::pattern({33, 17}, CV_8UC1, 2);
  icv::hw::DataDumperWriter writer(dir, icv::hw::DataDumperWriter::Type::Image, "/mono");
  writer.write_image(0, 5.0, 5.5, a);
  writer.write_image(1, 6.000001, 6.5, b);
  writer.close();
  writer.close();  // once only
  EXPECT_THROW(writer.write_image(2, 7.0, 7.5, a), std::logic_error);
  const auto data = lines_of(dir / "data.log");
  ASSERT_EQ(data.size(), 2u);
  EXPECT_EQ(data[0], "0 5.000000 5.500000 00000000.pgm [mono]");
  EXPECT_EQ(data[1], "1 6.000001 6.500000 00000001.pgm [mono]");
  EXPECT_EQ(lines_of(dir / "info.log").size(), 4u);

  const auto results = read_all(*icv::hw::open_source("datadumper:" + dir.string()));
  ASSERT_EQ(results.size(), 2u);
  EXPECT_TRUE(hw_test::same_pixels(results[0].frame.image, a));
  EXPECT_TRUE(hw_test::same_pixels(results[1].frame.image, b));
  EXPECT_NEAR(results[1].frame.timestamp, 6.000001, 1e-9);
  EXPECT_EQ(results[1].frame.sequence, 1);
}

TEST(DataDumperWriter, BottleLinesAreWrittenAsYarpdatadumperDoes) {
  hw_test::TempDir tmp;
  const auto dir = tmp / "det";
  {
    icv::hw::DataDumperWriter writer(dir, icv::hw::DataDumperWriter::Type::Bottle, "/icv/detections");
    writer.write_bottle(0, 1797187617.493964, 1797187617.494397, "(cup 0.9 10 20 50 80)");
    writer.write_bottle(1, 1797187617.594610, 1797187617.595182, "(cup 0.8 15 20 50 80)");
    EXPECT_THROW(writer.write_bottle(2, 1.0, 1.0, "two\nlines"), std::invalid_argument);
    EXPECT_THROW(writer.write_image(2, 1.0, 1.0, hw_test::pattern({4, 4}, CV_8UC3, 1)), std::logic_error);
  }
  const auto data = lines_of(dir / "data.log");
  ASSERT_EQ(data.size(), 2u);
  EXPECT_EQ(data[0], "0 1797187617.493964 1797187617.494397 (cup 0.9 10 20 50 80)");
  EXPECT_EQ(data[1], "1 1797187617.594610 1797187617.595182 (cup 0.8 15 20 50 80)");
  const auto info = lines_of(dir / "info.log");
  ASSERT_EQ(info.size(), 4u);
  EXPECT_EQ(info[0], "Type: Bottle;");
  // Read back as the real Bottle recording is: not images.
  EXPECT_NE(open_error("datadumper:" + dir.string()).find("holds Bottles"), std::string::npos);
}

TEST(DataDumperWriter, RefusesMissingParentsExistingRecordingsAndOddImages) {
  hw_test::TempDir tmp;
  using Type = icv::hw::DataDumperWriter::Type;
  EXPECT_THROW(icv::hw::DataDumperWriter(tmp / "no" / "rec", Type::Image, "/p"), SourceError);
  { icv::hw::DataDumperWriter first(tmp / "rec", Type::Image, "/p"); }
  EXPECT_THROW(icv::hw::DataDumperWriter(tmp / "rec", Type::Image, "/p"), SourceError);
  icv::hw::DataDumperWriter writer(tmp / "rec2/", Type::Image, "/p");  // trailing slash is fine
  EXPECT_TRUE(std::filesystem::exists(tmp / "rec2" / "info.log"));
  EXPECT_THROW(writer.write_image(0, 1, 1, cv::Mat()), std::invalid_argument);
  EXPECT_THROW(writer.write_image(0, 1, 1, cv::Mat(4, 4, CV_16UC1, cv::Scalar(1))), std::invalid_argument);
  EXPECT_TRUE(lines_of(tmp / "rec2" / "data.log").empty());
}

}  // namespace
