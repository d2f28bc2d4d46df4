// icv-run's expected failures and its robustness: bad flags and files (exit 2, one line, no
// output), corrupt and differently-sized frames (skipped and counted), SIGINT (flushed, exit 0).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>

#include <csignal>
#include <fstream>
#include <thread>

#include "run_support.hpp"

extern char** environ;

namespace {

using namespace icv_run_test;
using icv_test::run_tool;
using icv_test::TempDir;

fs::path green_ball(const TempDir& dir) {
  const fs::path cpp = dir / "GreenBall.cpp";
  if (!fs::exists(cpp)) std::ofstream(cpp) << kGreenBallCpp;
  return cpp;
}

void write_ball_frames(const TempDir& dir, const std::string& sub, int count, cv::Size size = {160, 120}) {
  fs::create_directories(dir / sub);
  for (int i = 0; i < count; ++i) {
    cv::Mat frame(size, CV_8UC3, cv::Scalar(10, 10, 10));
    cv::circle(frame, {20 + 5 * i, size.height / 2}, 10, cv::Scalar(0, 250, 0), cv::FILLED);
    cv::imwrite(dir / cv::format("%s/f%03d.png", sub.c_str(), i), frame);
  }
}

struct BadRun {
  std::string args;
  std::string expected;  // in the one-line message
};

TEST(IcvRunErrors, BadFlagsAndFilesGiveOneLineAndExitStatus2AndNoOutput) {
  TempDir dir;
  write_ball_frames(dir, "frames", 3);
  std::ofstream(dir / "bad.json") << "{ not json";
  std::ofstream(dir / "notes.txt") << "hello";
  const std::string ball = "--filter ball=" + q(green_ball(dir).string()) + " --cache " + q(dir / "cache");
  const std::string src = " --source dir:" + q(dir / "frames");
  const std::string out = " --detections " + q(dir / "out.jsonl");
  const std::vector<BadRun> cases = {
      {src + out, "--filter"},
      {ball + out, "no input"},
      {ball + src + " --left dir:" + q(dir / "frames") + " --right dir:" + q(dir / "frames") + out,
       "either --source"},
      {ball + " --left dir:" + q(dir / "frames") + out, "both --left and --right"},
      {ball + " --source nosuch:thing" + out, "nosuch:thing"},
      {ball + " --source dir:" + q(dir / "missing") + out, "missing"},
      {ball + " --source datadumper:" + q(dir / "frames") + out, "info.log"},
      {ball + " --source video:" + q(dir / "missing.mp4") + out, "missing.mp4"},
      {"--filter ball" + src + out, "NAME=PATH"},
      {"--filter ball=" + q(dir / "nosuch.json") + src + out, "nosuch.json"},
      {"--filter ball=" + q(dir / "bad.json") + src + out, "bad.json"},
      {"--filter ball=" + q(dir / "notes.txt") + src + out, "unknown filter type"},
      {"--filter 'b all='" + q(green_ball(dir).string()) + src + out, "name"},
      {ball + " --filter ball=" + q(green_ball(dir).string()) + src + out, "twice"},
      {ball + src + " --detections " + q(dir / "nofolder/out.jsonl"), "nofolder"},
      {ball + src + out + " --stats " + q(dir / "nofolder/s.json"), "nofolder"},
      {ball + src + out + " --masks " + q(dir / "nofolder/deeper/m"), "--masks"},
      {ball + src + out + " --record " + q(dir / "frames"), "not empty"},
      {ball + src + out + " --min-area 0", "--min-area"},
      {ball + src + out + " --pair sideways", "--pair"},
      {ball + src + out + " --max-frames -3", "--max-frames"},
  };
  for (const auto& c : cases) {
    const auto r = run_tool("icv-run", c.args, dir);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.err;
    EXPECT_EQ(icv_test::count_lines(r.err), 1) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(dir / "out.jsonl")) << c.args;
  }
}

TEST(IcvRunErrors, HelpAndVersion) {
  TempDir dir;
  const auto help = run_tool("icv-run", "--help", dir);
  EXPECT_EQ(help.status, 0);
  for (const char* flag : {"--filter", "--source", "--left", "--right", "--realtime", "--max-frames",
                           "--detections", "--overlay", "--record", "--stats", "--min-area"}) {
    EXPECT_NE(help.out.find(flag), std::string::npos) << flag;
  }
  const auto version = run_tool("icv-run", "--version", dir);
  EXPECT_EQ(version.status, 0);
  EXPECT_EQ(version.out.rfind("icv-run ", 0), 0u) << version.out;
}

TEST(IcvRunErrors, CorruptMissingAndResizedFramesAreSkippedAndCounted) {
  TempDir dir;
  write_ball_frames(dir, "frames", 6);
  std::ofstream(dir / "frames/f001.png", std::ios::trunc);                // zero bytes
  std::ofstream(dir / "frames/f002b.png") << "this is not a PNG file\n";  // text with an image name
  {
    const std::string png = icv_test::slurp(dir / "frames/f003.png");
    std::ofstream(dir / "frames/f003.png", std::ios::trunc | std::ios::binary)
        << png.substr(0, png.size() / 3);
  }
  cv::imwrite(dir / "frames/f004b.png", cv::Mat(60, 80, CV_8UC3, cv::Scalar(0, 255, 0)));  // another size
  const auto r = run_tool("icv-run",
                          "--filter ball=" + q(green_ball(dir).string()) + " --cache " + q(dir / "cache") +
                              " --source dir:" + q(dir / "frames") + " --detections " + q(dir / "d.jsonl") +
                              " --stats " + q(dir / "stats.json"),
                          dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto lines = json_lines(icv_test::slurp(dir / "d.jsonl"));
  // f000, f002, f004, f005 are good; a truncated PNG may still decode partly, so f003 is either.
  EXPECT_GE(lines.size(), 4u);
  EXPECT_LE(lines.size(), 5u);
  const auto stats = nlohmann::json::parse(icv_test::slurp(dir / "stats.json"));
  EXPECT_EQ(stats["frames"].get<std::size_t>(), lines.size());
  EXPECT_EQ(stats["skipped"].get<std::size_t>(), 8u - lines.size()) << stats.dump(2);
  const std::string reasons = stats["skip_reasons"].dump();
  for (const char* file : {"f001.png", "f002b.png", "f004b.png"}) {
    EXPECT_NE(reasons.find(file), std::string::npos) << file << " " << reasons;
    EXPECT_NE(r.err.find(file), std::string::npos) << file << " " << r.err;
  }
  EXPECT_NE(reasons.find("80x60"), std::string::npos) << reasons;
}

pid_t spawn(const std::vector<std::string>& argv, const fs::path& err) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return pid;
}

TEST(IcvRunErrors, SigintFlushesEverySinkAndExitsZero) {
  TempDir dir;
  write_ball_frames(dir, "frames", 25);
  // Compile first, so that the run starts at once.
  ASSERT_EQ(run_tool("icv-run",
                     "--filter ball=" + q(green_ball(dir).string()) + " --cache " + q(dir / "cache") +
                         " --compile-only",
                     dir)
                .status,
            0);
  // --realtime at 5 frames a second: 25 frames take 5 s; SIGINT comes once 3 detection lines are
  // out (each line is written whole as its frame is done), so more than 4 s before the end.
  const pid_t pid =
      spawn({(icv_test::bin_dir() / "icv-run").string(), "--filter", "ball=" + green_ball(dir).string(),
             "--cache", dir / "cache", "--source", "dir:" + (dir / "frames"), "--fps", "5", "--realtime",
             "--detections", dir / "d.jsonl", "--stats", dir / "stats.json", "--record", dir / "rec",
             "--overlay", dir / "overlay.mp4"},
            dir / "err.txt");
  ASSERT_GT(pid, 0);
  const bool started = eventually(
      [&] {
        return fs::exists(dir / "d.jsonl") && icv_test::count_lines(icv_test::slurp(dir / "d.jsonl")) >= 3;
      },
      std::chrono::seconds(120));
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  ASSERT_TRUE(started) << icv_test::slurp(dir / "err.txt");
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << icv_test::slurp(dir / "err.txt");
  EXPECT_EQ(WEXITSTATUS(status), 0) << icv_test::slurp(dir / "err.txt");
  const auto lines = json_lines(icv_test::slurp(dir / "d.jsonl"));  // every line parses
  EXPECT_GE(lines.size(), 3u);
  EXPECT_LT(lines.size(), 25u);
  const auto stats = nlohmann::json::parse(icv_test::slurp(dir / "stats.json"));
  EXPECT_TRUE(stats["interrupted"].get<bool>());
  EXPECT_EQ(stats["frames"].get<std::size_t>(), lines.size());
  EXPECT_EQ(icv_test::count_lines(icv_test::slurp(dir / "rec/left/data.log")),
            static_cast<int>(lines.size()));
  EXPECT_NE(icv_test::slurp(dir / "rec/left/info.log").find("[disconnected]"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "overlay.mp4")) << "the video is finished and renamed";
}

TEST(IcvRunErrors, MaxFramesStopsEarly) {
  TempDir dir;
  write_ball_frames(dir, "frames", 10);
  const auto r = run_tool("icv-run",
                          "--filter ball=" + q(green_ball(dir).string()) + " --cache " + q(dir / "cache") +
                              " --source dir:" + q(dir / "frames") + " --max-frames 4 --detections - --quiet",
                          dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(json_lines(r.out).size(), 4u);
}

TEST(IcvRunErrors, RealtimePlaysAtTheRecordedRate) {
  TempDir dir;
  write_ball_frames(dir, "frames", 6);
  const std::string filter = "--filter ball=" + q(green_ball(dir).string()) + " --cache " + q(dir / "cache");
  const std::string src = " --source dir:" + q(dir / "frames") + " --fps 10 --detections - --quiet --stats ";
  const auto fast = run_tool("icv-run", filter + src + q(dir / "fast.json"), dir);
  const auto paced = run_tool("icv-run", filter + src + q(dir / "paced.json") + " --realtime", dir);
  ASSERT_EQ(fast.status, 0) << fast.err;
  ASSERT_EQ(paced.status, 0) << paced.err;
  EXPECT_EQ(json_lines(paced.out).size(), 6u);
  const double fast_s = nlohmann::json::parse(icv_test::slurp(dir / "fast.json"))["wall_s"];
  const double paced_s = nlohmann::json::parse(icv_test::slurp(dir / "paced.json"))["wall_s"];
  EXPECT_GE(paced_s, 0.5) << "6 frames at 10 fps span 0.5 s";
  EXPECT_LT(fast_s, 0.5) << "without --realtime, tiny frames take far less";
}

}  // namespace
