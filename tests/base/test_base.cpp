// icv_base: atomic writes, JSON files, time stamps and the random generator.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <regex>
#include <set>

#include "error_of.hpp"
#include "icv/base/files.hpp"
#include "icv/base/rng.hpp"
#include "icv/base/time.hpp"

namespace {

namespace fs = std::filesystem;
using icv_test::error_of;

// A fresh folder per test, removed afterwards.
class BaseFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("icv_base_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  static std::string read(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }
  fs::path dir_;
};

TEST_F(BaseFiles, AtomicWriteReplacesTheFileAndLeavesNoTemporary) {
  const fs::path file = dir_ / "out.txt";
  icv::write_file_atomically(file, "first");
  icv::write_file_atomically(file, std::string("second\0bytes", 12));
  EXPECT_EQ(read(file), std::string("second\0bytes", 12));
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_)) ++entries;
  EXPECT_EQ(entries, 1);
}

TEST_F(BaseFiles, AtomicWriteIntoAMissingFolderNamesTheFileAndTheFolder) {
  const fs::path file = dir_ / "absent" / "out.txt";
  EXPECT_EQ(error_of([&] { icv::write_file_atomically(file, "x"); }),
            "'" + file.string() + "': folder '" + (dir_ / "absent").string() + "' does not exist");
  EXPECT_FALSE(fs::exists(file));
}

TEST_F(BaseFiles, ImagesAreEncodedByExtensionAndAnUnknownOneIsAnError) {
  const cv::Mat image(4, 6, CV_8UC3, cv::Scalar(10, 20, 30));
  icv::write_image_atomically(dir_ / "a.png", image);
  EXPECT_GT(fs::file_size(dir_ / "a.png"), 0u);
  const fs::path bad = dir_ / "a.notanimage";
  EXPECT_EQ(error_of([&] { icv::write_image_atomically(bad, image); }),
            "'" + bad.string() + "': cannot encode an image with this file extension");
  EXPECT_FALSE(fs::exists(bad));
}

TEST_F(BaseFiles, JsonFilesAreReadAndEachFailureNamesTheFile) {
  const fs::path good = dir_ / "good.json";
  icv::write_file_atomically(good, R"({"a": [1, 2]})");
  EXPECT_EQ(icv::read_json_file(good)["a"][1], 2);
  EXPECT_EQ(icv::last_json_file_read(), "'" + good.string() + "'");

  const fs::path missing = dir_ / "missing.json";
  EXPECT_EQ(error_of([&] { icv::read_json_file(missing, "--genome"); }),
            "--genome '" + missing.string() + "': cannot open");
  EXPECT_EQ(icv::last_json_file_read(), "--genome '" + missing.string() + "'");
  EXPECT_EQ(error_of([&] { icv::read_json_file(dir_); }),
            "'" + dir_.string() + "': is a folder, not a JSON file");
  const fs::path broken = dir_ / "broken.json";
  icv::write_file_atomically(broken, "{\"a\": ");
  EXPECT_TRUE(error_of([&] {
                icv::read_json_file(broken);
              }).starts_with("'" + broken.string() + "': not valid JSON ("));
}

TEST(BaseTime, UtcTimestampIsIso8601) {
  EXPECT_TRUE(std::regex_match(icv::utc_timestamp(), std::regex(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ)")))
      << icv::utc_timestamp();
}

TEST(Rng, SameSeedSameStream) {
  icv::Rng a(42), b(42), c(43);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.next(), b.next());
  EXPECT_NE(a.next(), c.next());
  for (int i = 0; i < 10000; ++i) {
    const int v = a.uniform_int(-16, 16);
    ASSERT_GE(v, -16);
    ASSERT_LE(v, 16);
  }
}

TEST(Rng, TheStreamIsTheSameOnEveryPlatform) {
  // xoshiro256** seeded by splitmix64: a seed must name the same run everywhere, so the first
  // values are pinned (a change here invalidates every recorded seed and checkpoint).
  icv::Rng rng(1);
  EXPECT_EQ(rng.next(), 0xb3f2af6d0fc710c5ULL);
  EXPECT_EQ(rng.next(), 0x853b559647364ceaULL);
  icv::Rng restored;
  restored.set_state(rng.state());
  EXPECT_EQ(restored.next(), rng.next());
  std::set<int> seen;
  icv::Rng faces(5);
  for (int i = 0; i < 600; ++i) seen.insert(faces.uniform_int(1, 6));
  EXPECT_EQ(seen, (std::set<int>{1, 2, 3, 4, 5, 6}));
}

}  // namespace
