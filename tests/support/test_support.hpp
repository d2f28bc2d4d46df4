// Helpers shared by the tests: where the reference data live, and skipping when they do not.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace icv_test {

inline std::filesystem::path shared_dir() { return std::filesystem::path(ICV_SHARED_DIR); }
inline std::filesystem::path source_dir() { return std::filesystem::path(ICV_SOURCE_DIR); }
inline std::filesystem::path bin_dir() { return std::filesystem::path(ICV_BIN_DIR); }

// The path of a file under ../shared/datasets, or an empty path when the data are absent.
inline std::filesystem::path dataset_path(const std::string& relative) {
  auto p = shared_dir() / "datasets" / relative;
  return std::filesystem::exists(p) ? p : std::filesystem::path();
}

}  // namespace icv_test

// Skips the current test with a clear message when a dataset under ../shared is absent.
#define ICV_REQUIRE_DATASET(var, relative)                                                 \
  const auto var = ::icv_test::dataset_path(relative);                                     \
  if (var.empty()) {                                                                       \
    GTEST_SKIP() << "dataset ../shared/datasets/" << (relative)                            \
                 << " is absent (set ICV_SHARED_DIR at configure time to where it lives)"; \
  }
