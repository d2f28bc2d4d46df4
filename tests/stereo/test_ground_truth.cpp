// Ground-truth readers: PFM round trips (both byte orders, infinities kept), the real Middlebury
// PFM and aloe PNG as their provenance describes them, the 16-bit PNG writer, and bad files, each
// with an error naming the file.
#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <fstream>
#include <limits>

#include "icv/base/error.hpp"
#include "icv/stereo/disparity.hpp"
#include "icv/stereo/ground_truth.hpp"
#include "stereo_test_util.hpp"
#include "tool_runner.hpp"

namespace {

namespace st = icv::stereo;
using icv_test::TempDir;

void write_bytes(const std::string& file, const std::string& bytes) {
  std::ofstream out(file, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// The message of the InputError that reading `file` throws, "" when it does not throw.
std::string pfm_error(const std::string& file) {
  try {
    st::read_pfm(file);
  } catch (const icv::InputError& e) {
    return e.what();
  }
  return "";
}

cv::Mat1f sample_map() {
  cv::Mat1f m(3, 4);
  for (int y = 0; y < 3; ++y) {
    for (int x = 0; x < 4; ++x) m(y, x) = static_cast<float>(10 * y + x) + 0.25f;
  }
  m(0, 1) = st::kUnknown;
  m(2, 3) = -1.5f;
  return m;
}

TEST(Pfm, RoundTripKeepsValuesInfinitiesAndRowOrder) {
  TempDir dir;
  const cv::Mat1f m = sample_map();
  st::write_pfm(dir / "m.pfm", m);
  const cv::Mat1f back = st::read_pfm(dir / "m.pfm");
  ASSERT_EQ(back.size(), m.size());
  for (int y = 0; y < 3; ++y) {
    for (int x = 0; x < 4; ++x)
      EXPECT_EQ(std::bit_cast<std::uint32_t>(back(y, x)), std::bit_cast<std::uint32_t>(m(y, x)));
  }
  // The header is Middlebury's: grey, little-endian (negative scale), and rows bottom to top.
  const std::string bytes = icv_test::slurp(dir / "m.pfm");
  ASSERT_EQ(bytes.substr(0, 10), "Pf\n4 3\n-1\n");
  float first = 0;
  std::memcpy(&first, bytes.data() + 10, 4);
  EXPECT_EQ(first, m(2, 0));  // the bottom row comes first
}

TEST(Pfm, ReadsBigEndianFiles) {
  TempDir dir;
  std::string bytes = "Pf\n2 1\n1.0\n";
  for (float v : {1.5f, -2.0f}) {
    std::uint32_t u = std::bit_cast<std::uint32_t>(v);
    for (int shift = 24; shift >= 0; shift -= 8) bytes.push_back(static_cast<char>((u >> shift) & 0xff));
  }
  write_bytes(dir / "be.pfm", bytes);
  const cv::Mat1f m = st::read_pfm(dir / "be.pfm");
  ASSERT_EQ(m.size(), cv::Size(2, 1));
  EXPECT_EQ(m(0, 0), 1.5f);
  EXPECT_EQ(m(0, 1), -2.0f);
}

TEST(Pfm, TheMiddleburyMotorcycleAsItsProvenanceSays) {
  ICV_REQUIRE_DATASET(dir, stereo_test::kMotorcycle);
  const cv::Mat1f gt = st::read_ground_truth(dir / "motorcycle_disp.pfm");
  ASSERT_EQ(gt.size(), cv::Size(741, 500));
  int unknown = 0;
  double lo = 1e9, hi = -1e9;
  for (float v : gt) {
    if (!st::known(v)) {
      ++unknown;
      continue;
    }
    lo = std::min(lo, static_cast<double>(v));
    hi = std::max(hi, static_cast<double>(v));
  }
  EXPECT_EQ(unknown, 27226);  // "inf = no GT (27226 px)"
  EXPECT_GT(lo, 5.0);
  EXPECT_LT(hi, 70.0);
}

TEST(DisparityPng, TheAloeGroundTruthAsItsProvenanceSays) {
  ICV_REQUIRE_DATASET(dir, stereo_test::kAloe);
  const cv::Mat1f gt = st::read_ground_truth(dir / "aloeGT.png");
  ASSERT_EQ(gt.size(), cv::Size(1282, 1110));
  int unknown = 0;
  for (float v : gt) unknown += !st::known(v);
  // "0 = unknown (3.5% of pixels)"
  EXPECT_NEAR(100.0 * unknown / static_cast<double>(gt.total()), 3.5, 0.1);
  // A scale divides: the same file read as if stored at 4 per pixel.
  const cv::Mat1f quarter = st::read_disparity_png(dir / "aloeGT.png", 4.0);
  EXPECT_FLOAT_EQ(quarter(555, 641) * 4.0f, gt(555, 641));
}

TEST(DisparityPng, SixteenBitRoundTrip) {
  TempDir dir;
  cv::Mat1f m = sample_map();
  m(1, 1) = 300.0f;  // beyond 255.996 px: saturates
  st::write_disparity_png16(dir / "d.png", m);
  const cv::Mat1f back = st::read_disparity_png(dir / "d.png", 256.0);
  for (int y = 0; y < 3; ++y) {
    for (int x = 0; x < 4; ++x) {
      const float v = m(y, x);
      if (!st::known(v) || v < 0) {
        EXPECT_FALSE(st::known(back(y, x))) << y << "," << x;
      } else {
        EXPECT_NEAR(back(y, x), std::min(v, 65535.0f / 256), 0.5 / 256) << y << "," << x;
      }
    }
  }
}

TEST(GroundTruthFiles, BadPfmFilesNameTheFileAndTheProblem) {
  TempDir dir;
  struct Case {
    const char* name;
    std::string bytes;
    const char* problem;
  };
  const std::string four_floats(16, '\0');
  const std::vector<Case> cases = {
      {"empty.pfm", "", "not a PFM file"},
      {"magic.pfm", "P6\n2 2\n255\n" + four_floats, "no 'Pf' magic"},
      {"colour.pfm", "PF\n2 2\n-1\n" + four_floats, "colour PFM"},
      {"width.pfm", "Pf\nx 2\n-1\n" + four_floats, "width 'x' is not a positive integer"},
      {"height.pfm", "Pf\n2 0\n-1\n" + four_floats, "height must be positive"},
      {"negative.pfm", "Pf\n-2 2\n-1\n" + four_floats, "width '-2' is not a positive integer"},
      {"scale.pfm", "Pf\n2 2\n0\n" + four_floats, "scale '0' is not a non-zero number"},
      {"scale2.pfm", "Pf\n2 2\nabc\n" + four_floats, "scale 'abc'"},
      {"short.pfm", "Pf\n2 2\n-1\n" + std::string(15, '\0'), "truncated"},
      {"header.pfm", "Pf\n2 2", "header ends"},
      {"huge.pfm", "Pf\n999999999 999999999\n-1\n" + four_floats, "larger than this reader accepts"},
  };
  for (const Case& c : cases) {
    write_bytes(dir / c.name, c.bytes);
    const std::string message = pfm_error(dir / c.name);
    EXPECT_NE(message.find(c.name), std::string::npos) << c.name << ": " << message;
    EXPECT_NE(message.find(c.problem), std::string::npos) << c.name << ": " << message;
  }
  EXPECT_NE(pfm_error(dir / "absent.pfm").find("no such file"), std::string::npos);
}

TEST(GroundTruthFiles, BadPngAndExtension) {
  TempDir dir;
  cv::imwrite(dir / "rgb.png", cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3)));
  write_bytes(dir / "junk.png", "not a png");
  write_bytes(dir / "gt.txt", "1 2 3");
  EXPECT_THROW(st::read_ground_truth(dir / "rgb.png"), icv::InputError);
  EXPECT_THROW(st::read_ground_truth(dir / "junk.png"), icv::InputError);
  EXPECT_THROW(st::read_ground_truth(dir / "gt.txt"), icv::InputError);
  EXPECT_THROW(st::read_ground_truth(dir / "absent.png"), icv::InputError);
  EXPECT_THROW(st::read_disparity_png(dir / "rgb.png", 0.0), icv::InputError);
  try {
    st::read_ground_truth(dir / "rgb.png");
  } catch (const icv::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("rgb.png"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("single-channel"), std::string::npos);
  }
  // Writing into a folder that does not exist: an error, no file.
  EXPECT_THROW(st::write_pfm(dir / "no/such/dir.pfm", sample_map()), icv::InputError);
  EXPECT_THROW(st::write_pfm(dir / "empty.pfm", cv::Mat1f()), icv::InputError);
}

}  // namespace
