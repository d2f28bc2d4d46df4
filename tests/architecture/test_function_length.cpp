// The project's code stays readable in short functions (issue 18): no function in a library over
// 100 lines unless a comment containing "long:" in the 3 lines above it says why, and no function
// in a tool's main file (tools/*.cpp: flag parsing and one call) over 60 lines.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "function_scan.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;

constexpr int kLibraryLimit = 100;
constexpr int kToolLimit = 60;

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

bool is_source(const fs::path& p) { return p.extension() == ".cpp" || p.extension() == ".hpp"; }

// The .cpp and .hpp files under the source tree's `folders`, sorted, as paths relative to it.
std::vector<fs::path> sources_under(const std::vector<std::string>& folders) {
  const fs::path root = icv_test::source_dir();
  std::vector<fs::path> files;
  for (const auto& folder : folders) {
    if (!fs::is_directory(root / folder)) continue;
    for (const auto& entry : fs::recursive_directory_iterator(root / folder))
      if (entry.is_regular_file() && is_source(entry.path()))
        files.push_back(fs::relative(entry.path(), root));
  }
  std::sort(files.begin(), files.end());
  return files;
}

// A tool's main file: tools/NAME.cpp (tools/bench and tools/common are libraries).
bool is_tool_main(const fs::path& relative) {
  return relative.parent_path() == "tools" && relative.extension() == ".cpp";
}

// "long:" (any case) in the comment lines just above the function or in its signature.
bool explains_its_length(const std::vector<std::string>& lines, const icv_test::FunctionBody& f) {
  const int from = std::max(1, f.first_line - 3);
  for (int l = from; l <= f.brace_line && l <= static_cast<int>(lines.size()); ++l) {
    std::string line = lines[static_cast<std::size_t>(l - 1)];
    std::transform(line.begin(), line.end(), line.begin(), [](unsigned char c) { return std::tolower(c); });
    const auto comment = line.find("//");
    if (comment != std::string::npos && line.find("long:", comment) != std::string::npos) return true;
  }
  return false;
}

// file:line, length and signature of every function of `files` over its limit.
std::vector<std::string> too_long(const std::vector<fs::path>& files, bool tools) {
  std::vector<std::string> found;
  for (const auto& file : files) {
    if (is_tool_main(file) != tools) continue;
    const std::string text = read_text(icv_test::source_dir() / file);
    const std::vector<std::string> lines = split_lines(text);
    for (const auto& f : icv_test::function_bodies(text)) {
      const int limit = tools ? kToolLimit : kLibraryLimit;
      if (f.lines() <= limit) continue;
      if (!tools && (explains_its_length(lines, f))) continue;
      found.push_back(file.string() + ":" + std::to_string(f.first_line) + ": " + std::to_string(f.lines()) +
                      " lines (limit " + std::to_string(limit) + "): " + f.name.substr(0, 100));
    }
  }
  return found;
}

const std::vector<std::string> kCodeFolders = {"base",     "cgpip", "codegen", "datasets",
                                               "hardware", "mpi",   "runtime", "tools"};

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += "  " + s + "\n";
  return out;
}

TEST(FunctionLength, LibraryFunctionsAreAtMost100LinesOrSayWhy) {
  const auto files = sources_under(kCodeFolders);
  ASSERT_GT(files.size(), 50u) << "no sources under " << icv_test::source_dir();
  const auto found = too_long(files, false);
  EXPECT_TRUE(found.empty()) << "split these functions, or say why one reads best whole in a comment with "
                                "\"long:\" in the 3 lines above it:\n"
                             << joined(found);
}

TEST(FunctionLength, ToolFunctionsAreAtMost60Lines) {
  const auto found = too_long(sources_under({"tools"}), true);
  EXPECT_TRUE(found.empty()) << "tools are flag parsing and one call; move the logic into a library:\n"
                             << joined(found);
}

// The scanner itself, on the shapes it must tell apart.
TEST(FunctionScan, FindsFunctionBodiesAndTheirLengths) {
  // (Not R"cpp(: clang-format would reformat it.)
  const std::string source = R"src(// a comment with a { brace
#define MACRO(x) void x() { }
namespace a {
struct S : B {
  S(int v) : v_{v}, w_(v) {
    call("}");
  }
  int get() const { return v_; }
  int v_, w_;
};
constexpr int kTable[] = {1, 2, 3};
const auto f = [](int x) { return x; };
template <class T>
auto g(T t) -> a::T {
  auto h = [&] {
    return '{';
  };
  return 1'000 + t;
}
}  // namespace a
)src";
  const auto bodies = icv_test::function_bodies(source);
  ASSERT_EQ(bodies.size(), 3u);
  EXPECT_EQ(bodies[0].brace_line, 5);
  EXPECT_EQ(bodies[0].lines(), 3);
  EXPECT_NE(bodies[0].name.find("S(int v)"), std::string::npos) << bodies[0].name;
  EXPECT_EQ(bodies[1].lines(), 1);
  EXPECT_EQ(bodies[2].first_line, 13);
  EXPECT_EQ(bodies[2].brace_line, 14);
  EXPECT_EQ(bodies[2].lines(), 6);
}

}  // namespace
