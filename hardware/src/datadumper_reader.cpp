// datadumper:PATH: a yarpdatadumper image recording (info.log, data.log, numbered frame files).
// See ../shared/docs/yarp-protocol.md, "dataDumper recordings".
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "detail.hpp"

namespace icv::hw::detail {
namespace {

struct Entry {
  std::int64_t sequence = 0;
  double time = 0.0;  // the first time column: the sender's stamp when there is one
  std::string file;
  int line = 0;
};

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r");
  return s.substr(first, last - first + 1);
}

// "Type: Image:png;" -> "Image:png"; empty when the line is not "key: value;".
std::string field_value(std::string_view line, std::string_view key) {
  line = trim(line);
  if (line.substr(0, key.size()) != key) return {};
  std::string_view value = trim(line.substr(key.size()));
  if (!value.empty() && value.back() == ';') value.remove_suffix(1);
  return std::string(trim(value));
}

std::vector<std::string> read_lines(const std::string& spec, const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw SourceError(spec + ": cannot read " + path.string());
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  if (in.bad()) throw SourceError(spec + ": cannot read " + path.string());
  return lines;
}

std::vector<std::string> split(std::string_view line) {
  std::vector<std::string> tokens;
  std::istringstream in{std::string(line)};
  for (std::string token; in >> token;) tokens.push_back(token);
  return tokens;
}

template <typename T>
bool parse_number(const std::string& token, T& value) {
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, value);
  return ec == std::errc() && ptr == end;
}

bool is_number(const std::string& token) {
  double ignored = 0.0;
  return parse_number(token, ignored);
}

// The number of time columns data.log lines carry, from info.log (which is also checked to
// describe an image recording).
int time_columns(const std::string& spec, const std::filesystem::path& info_path,
                 const std::vector<std::string>& data_lines) {
  const std::vector<std::string> info = read_lines(spec, info_path);
  const std::string type = info.empty() ? std::string() : field_value(info[0], "Type:");
  if (type.empty()) {
    throw SourceError(spec + ": " + info_path.string() + " line 1: expected 'Type: ...;'");
  }
  if (type == "Bottle") throw SourceError(spec + ": the recording holds Bottles, not images");
  if (type != "Image" && type.rfind("Image:", 0) != 0) {
    throw SourceError(spec + ": the recording holds " + type + ", not images (" + info_path.string() +
                      " line 1)");
  }
  const std::string stamp = info.size() > 1 ? field_value(info[1], "Stamp:") : std::string();
  if (stamp == "tx+rx") return 2;
  if (stamp == "tx" || stamp == "rx") return 1;
  if (!stamp.empty()) {
    throw SourceError(spec + ": " + info_path.string() + " line 2: unknown stamp '" + stamp + "'");
  }
  // No Stamp line (older yarpdatadumper): the first item's line tells.
  for (const std::string& line : data_lines) {
    const auto tokens = split(line);
    if (tokens.empty()) continue;
    return tokens.size() > 3 && is_number(tokens[1]) && is_number(tokens[2]) ? 2 : 1;
  }
  return 1;
}

std::vector<Entry> parse_data_log(const std::string& spec, const std::filesystem::path& path,
                                  const std::vector<std::string>& lines, int times) {
  std::vector<Entry> entries;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto tokens = split(lines[i]);
    if (tokens.empty()) continue;
    const int line = static_cast<int>(i + 1);
    const auto where = [&] { return spec + ": " + path.string() + " line " + std::to_string(line); };
    const auto columns = static_cast<std::size_t>(times + 2);
    if (tokens.size() < columns) {
      throw SourceError(where() + ": expected " +
                        (times == 2 ? "'seq tx rx file [pixcode]'" : "'seq time file [pixcode]'") +
                        ", got '" + std::string(trim(lines[i])) + "'");
    }
    Entry e;
    e.line = line;
    if (!parse_number(tokens[0], e.sequence)) {
      throw SourceError(where() + ": sequence '" + tokens[0] + "' is not an integer");
    }
    for (int t = 1; t <= times; ++t) {
      double value = 0.0;
      if (!parse_number(tokens[static_cast<std::size_t>(t)], value) || !std::isfinite(value)) {
        throw SourceError(where() + ": time '" + tokens[static_cast<std::size_t>(t)] + "' is not a number");
      }
      if (t == 1) e.time = value;
    }
    e.file = tokens[columns - 1];
    entries.push_back(std::move(e));
  }
  return entries;
}

class DataDumperSource final : public FrameSource {
 public:
  DataDumperSource(SourceInfo info, std::filesystem::path dir, std::vector<Entry> entries)
      : info_(std::move(info)), dir_(std::move(dir)), entries_(std::move(entries)) {}

  ReadResult next() override {
    if (next_ >= entries_.size()) return {};
    const Entry& e = entries_[next_];
    const auto index = static_cast<std::int64_t>(next_++);
    const std::filesystem::path path = dir_ / e.file;
    LoadedImage loaded = load_image_file(path);
    if (!loaded.error.empty()) {
      ReadResult r = make_skipped(
          e.time, index, path.string(),
          path.string() + ": " + loaded.error + " (data.log line " + std::to_string(e.line) + ")");
      r.frame.sequence = e.sequence;
      return r;
    }
    return make_frame(std::move(loaded.image), e.time, index, e.sequence, path.string());
  }

  const SourceInfo& info() const override { return info_; }

 private:
  SourceInfo info_;
  std::filesystem::path dir_;
  std::vector<Entry> entries_;
  std::size_t next_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> open_datadumper(const std::string& spec, const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) throw SourceError(spec + ": no such folder");
  const std::filesystem::path info_path = dir / "info.log", data_path = dir / "data.log";
  if (!std::filesystem::is_regular_file(info_path, ec)) {
    throw SourceError(spec + ": no " + info_path.string() + " (not a yarpdatadumper folder?)");
  }
  if (!std::filesystem::is_regular_file(data_path, ec)) {
    throw SourceError(spec + ": no " + data_path.string());
  }
  const std::vector<std::string> data_lines = read_lines(spec, data_path);
  const int times = time_columns(spec, info_path, data_lines);
  std::vector<Entry> entries = parse_data_log(spec, data_path, data_lines, times);
  if (entries.empty()) throw SourceError(spec + ": " + data_path.string() + " lists no frames");

  SourceInfo info;
  info.spec = spec;
  info.kind = "datadumper";
  info.frame_count = static_cast<std::int64_t>(entries.size());
  const double span = entries.back().time - entries.front().time;
  if (entries.size() > 1 && span > 0.0) {
    info.nominal_fps = static_cast<double>(entries.size() - 1) / span;
  }
  return std::make_unique<DataDumperSource>(std::move(info), dir, std::move(entries));
}

}  // namespace icv::hw::detail
