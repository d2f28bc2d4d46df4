// icv-run end to end on real recordings: the YARP dataDumper sample (mono and stereo), real iCub
// frames, the DAVIS sequence with its masks, a video file, and a recording written and read back.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <opencv2/videoio.hpp>

#include "run_support.hpp"

namespace {

using namespace icv_run_test;
using icv_test::run_tool;
using icv_test::TempDir;

fs::path write_green_ball(const TempDir& dir) {
  const fs::path cpp = dir / "GreenBall.cpp";
  std::ofstream(cpp) << kGreenBallCpp;
  return cpp;
}

TEST(IcvRunSources, DataDumperSampleGivesOneLineAFrameWithItsStampAndSequence) {
  ICV_REQUIRE_DATASET(sample, "yarp-datadumper-sample/icub_cam_left");
  TempDir dir;
  const auto r =
      run_tool("icv-run",
               "--filter ball=" + q(write_green_ball(dir).string()) + " --cache " + q(dir / "cache") +
                   " --source datadumper:" + q(sample.string()) + " --detections - --quiet",
               dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto lines = json_lines(r.out);
  ASSERT_EQ(lines.size(), 6u);
  const double tx[] = {1797187644.542420, 1797187644.642420, 1797187644.742420,
                       1797187644.842420, 1797187644.942420, 1797187645.042420};
  for (std::size_t i = 0; i < lines.size(); ++i) {
    EXPECT_EQ(lines[i]["frame"], i);
    EXPECT_NEAR(lines[i]["timestamp"].get<double>(), tx[i], 1e-6);
    EXPECT_EQ(lines[i]["eyes"]["left"]["sequence"], i);
    // The test pattern is one ball: one blob, green ring and cyan core together, inside the frame.
    const auto& blobs = lines[i]["filters"]["ball"]["left"]["blobs"];
    ASSERT_EQ(blobs.size(), 1u) << lines[i].dump();
    EXPECT_GT(blobs[0]["area"].get<int>(), 200);
    EXPECT_LT(blobs[0]["area"].get<int>(), 160 * 120 / 4);
    const double cx = blobs[0]["cx"], cy = blobs[0]["cy"];
    EXPECT_GT(cx, 20);
    EXPECT_LT(cx, 140);
    EXPECT_GT(cy, 20);
    EXPECT_LT(cy, 100);
  }
  // Frames 0 and 3 are the same picture (identical files): the same blob.
  EXPECT_EQ(lines[0]["filters"]["ball"]["left"]["blobs"], lines[3]["filters"]["ball"]["left"]["blobs"]);
}

TEST(IcvRunSources, StereoPairsTheTwoRecordingsOfOneStreamByTimestamp) {
  // Two dumpers recorded the same camera: the PPM one got frames 0..5, the PNG one 1..6 (by the
  // sender's stamps). By timestamp, five pairs match; each side has one frame without a partner,
  // and both eyes of a pair are the same frame, so their blobs agree exactly.
  ICV_REQUIRE_DATASET(ppm, "yarp-datadumper-sample/icub_cam_left");
  ICV_REQUIRE_DATASET(png, "yarp-datadumper-sample/icub_cam_left_png");
  TempDir dir;
  const auto r =
      run_tool("icv-run",
               "--filter ball=" + q(write_green_ball(dir).string()) + " --cache " + q(dir / "cache") +
                   " --left datadumper:" + q(ppm.string()) + " --right datadumper:" + q(png.string()) +
                   " --detections - --stats " + q(dir / "stats.json"),
               dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto lines = json_lines(r.out);
  ASSERT_EQ(lines.size(), 5u);
  for (const auto& line : lines) {
    EXPECT_NEAR(line["eyes"]["left"]["timestamp"].get<double>(),
                line["eyes"]["right"]["timestamp"].get<double>(), 1e-6);
    EXPECT_EQ(line["filters"]["ball"]["left"]["blobs"], line["filters"]["ball"]["right"]["blobs"]);
  }
  const auto stats = nlohmann::json::parse(icv_test::slurp(dir / "stats.json"));
  EXPECT_EQ(stats["frames"], 5);
  EXPECT_EQ(stats["input"]["unmatched_left"], 1);
  EXPECT_EQ(stats["input"]["unmatched_right"], 1);
  for (const char* stage : {"input", "channels", "filters", "blobs", "sinks"}) {
    EXPECT_EQ(stats["stages"][stage]["count"], 5) << stage;
  }
  EXPECT_EQ(stats["filters"]["ball"]["count"], 10);               // both eyes
  EXPECT_NE(r.err.find("5 frames"), std::string::npos) << r.err;  // the summary at exit
}

TEST(IcvRunSources, StereoByIndexPairsEveryFrame) {
  ICV_REQUIRE_DATASET(ppm, "yarp-datadumper-sample/icub_cam_left");
  ICV_REQUIRE_DATASET(png, "yarp-datadumper-sample/icub_cam_left_png");
  TempDir dir;
  const auto r =
      run_tool("icv-run",
               "--filter ball=" + q(write_green_ball(dir).string()) + " --cache " + q(dir / "cache") +
                   " --left datadumper:" + q(ppm.string()) + " --right datadumper:" + q(png.string()) +
                   " --pair index --detections - --quiet",
               dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(json_lines(r.out).size(), 6u);
}

// The project's own demo data: a tea-box genome evolved on two rendered frames.
fs::path demo_genome(fs::path& data_dir) {
  data_dir = icv_test::bin_dir().parent_path() / "test-fixtures" / "demo-data";
  if (!fs::exists(data_dir / "manifest.json")) {
    TempDir scratch;
    const auto r = run_tool("icv-make-demo", "--out " + q(data_dir.string()) + " --seed 1", scratch);
    if (r.status != 0) throw std::runtime_error("icv-make-demo failed: " + r.err);
  }
  return evolved_genome("demo-teabox", "--dataset " + q((data_dir / "manifest.json").string()) +
                                           " --max-evals 3000 --seed 1 --threads 2");
}

TEST(IcvRunSources, MasksOnRealIcubFramesEqualCgpipApplyAndTheOverlayVideoHasEveryFrame) {
  ICV_REQUIRE_DATASET(stream, "icub-camera-fingers-sample/Left_Camera_Stream_1-30");
  fs::path data;
  const fs::path genome = demo_genome(data);
  TempDir dir;
  const auto r = run_tool("icv-run",
                          "--filter teabox=" + q(genome.string()) + " --source dir:" + q(stream.string()) +
                              " --masks " + q(dir / "masks") + " --overlay " + q(dir / "overlay.mp4") +
                              " --detections " + q(dir / "d.jsonl") + " --quiet",
                          dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(json_lines(icv_test::slurp(dir / "d.jsonl")).size(), 30u);
  // The reference: cgpip-apply on the same frames.
  std::string images;
  for (int i = 1; i <= 30; i += 7) images += " " + q((stream / cv::format("%04d.jpg", i)).string());
  ASSERT_EQ(run_tool("cgpip-apply", q(genome.string()) + images + " --out " + q(dir / "ref"), dir).status, 0);
  for (int i = 1; i <= 30; i += 7) {
    const cv::Mat ours = cv::imread(dir / cv::format("masks/teabox/%08d.png", i - 1), cv::IMREAD_UNCHANGED);
    const cv::Mat ref = cv::imread(dir / cv::format("ref/%04d.png", i), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(ours.empty());
    ASSERT_FALSE(ref.empty());
    EXPECT_EQ(ours.size(), cv::Size(640, 480));
    EXPECT_EQ(cv::countNonZero(ours != ref), 0) << "frame " << i;
  }
  cv::VideoCapture video(dir / "overlay.mp4", cv::CAP_FFMPEG);
  ASSERT_TRUE(video.isOpened());
  int frames = 0;
  for (cv::Mat f; video.read(f); ++frames) EXPECT_EQ(f.size(), cv::Size(640, 480));
  EXPECT_EQ(frames, 30);
  EXPECT_FALSE(fs::exists(dir / ".overlay.tmp.mp4"));
}

TEST(IcvRunSources, ACommitteeGenomeGivesCgpipApplysMasks) {
  fs::path data;
  (void)demo_genome(data);
  const fs::path committee =
      evolved_genome("demo-committee", "--dataset " + q((data / "manifest.json").string()) +
                                           " --max-evals 3000 --seed 2 --committee 3");
  // A committee (version 2, or 3 when the search also kept a shape step: icv-run applies both).
  const auto doc = nlohmann::json::parse(icv_test::slurp(committee));
  ASSERT_TRUE(doc.contains("committee")) << doc.dump();
  ASSERT_EQ(doc["version"], doc.contains("shape") ? 3 : 2);
  TempDir dir;
  const auto r =
      run_tool("icv-run",
               "--filter box=" + q(committee.string()) + " --source dir:" + q((data / "images").string()) +
                   " --masks " + q(dir / "masks") + " --quiet",
               dir);
  ASSERT_EQ(r.status, 0) << r.err;
  std::vector<fs::path> images;
  for (const auto& e : fs::directory_iterator(data / "images")) images.push_back(e.path());
  std::sort(images.begin(), images.end());
  ASSERT_FALSE(images.empty());
  std::string args;
  for (const auto& p : images) args += " " + q(p.string());
  ASSERT_EQ(run_tool("cgpip-apply", q(committee.string()) + args + " --out " + q(dir / "ref"), dir).status,
            0);
  for (std::size_t i = 0; i < images.size(); ++i) {
    const cv::Mat ours =
        cv::imread(dir / cv::format("masks/box/%08d.png", static_cast<int>(i)), cv::IMREAD_UNCHANGED);
    const cv::Mat ref = cv::imread(dir / ("ref/" + images[i].stem().string() + ".png"), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(ours.empty()) << i;
    ASSERT_FALSE(ref.empty()) << images[i];
    EXPECT_EQ(cv::countNonZero(ours != ref), 0) << images[i];
  }
}

TEST(IcvRunSources, DavisBlackswanPerFrameMccOfAnEvolvedFilter) {
  // Trained on frames 0 and 25 of the sequence, scored on the other 48 through icv-run's masks.
  ICV_REQUIRE_DATASET(seq, "davis2016-sample/blackswan");
  const auto pair = [&](int i) {
    return q((seq / cv::format("images/%05d.jpg", i)).string()) + ":" +
           q((seq / cv::format("masks/%05d.png", i)).string());
  };
  const fs::path genome = evolved_genome(
      "blackswan", "--train " + pair(0) + " --train " + pair(25) + " --max-evals 6000 --seed 1 --threads 2");
  TempDir dir;
  const auto r =
      run_tool("icv-run",
               "--filter swan=" + q(genome.string()) + " --source dir:" + q((seq / "images").string()) +
                   " --masks " + q(dir / "masks") + " --detections " + q(dir / "d.jsonl") + " --quiet",
               dir);
  ASSERT_EQ(r.status, 0) << r.err;
  std::vector<std::pair<cv::Mat, cv::Mat>> test_frames;
  int frames_with_object_found = 0;
  for (int i = 0; i < 50; ++i) {
    if (i == 0 || i == 25) continue;
    cv::Mat ours = cv::imread(dir / cv::format("masks/swan/%08d.png", i), cv::IMREAD_GRAYSCALE);
    cv::Mat truth = cv::imread((seq / cv::format("masks/%05d.png", i)).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(ours.empty()) << i;
    const double frame_mcc = pooled_mcc({{ours, truth}});
    frames_with_object_found += frame_mcc > 0.3;
    test_frames.emplace_back(ours, truth);
  }
  const double mcc = pooled_mcc(test_frames);
  RecordProperty("pooled_test_mcc", std::to_string(mcc));
  EXPECT_GT(mcc, 0.5) << "pooled MCC over the 48 test frames";
  EXPECT_GE(frames_with_object_found, 40);
  // The largest blob sits on the swan: its centroid lies inside the true mask's bounding box.
  const auto lines = json_lines(icv_test::slurp(dir / "d.jsonl"));
  ASSERT_EQ(lines.size(), 50u);
  int centred = 0;
  for (int i = 0; i < 50; ++i) {
    const auto& blobs = lines[i]["filters"]["swan"]["left"]["blobs"];
    if (blobs.empty()) continue;
    const cv::Mat truth = cv::imread((seq / cv::format("masks/%05d.png", i)).string(), cv::IMREAD_GRAYSCALE);
    const cv::Rect box = cv::boundingRect(truth);
    centred += box.contains(cv::Point(static_cast<int>(blobs[0]["cx"].get<double>()),
                                      static_cast<int>(blobs[0]["cy"].get<double>())));
  }
  EXPECT_GE(centred, 40);
}

TEST(IcvRunSources, VideoFileSource) {
  TempDir dir;
  cv::VideoWriter writer(dir / "clip.avi", cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25.0,
                         {160, 120});
  ASSERT_TRUE(writer.isOpened());
  for (int i = 0; i < 12; ++i) {
    cv::Mat frame(120, 160, CV_8UC3, cv::Scalar(0, 0, 0));
    cv::circle(frame, {30 + 8 * i, 60}, 15, cv::Scalar(0, 255, 0), cv::FILLED);
    writer.write(frame);
  }
  writer.release();
  const auto r =
      run_tool("icv-run",
               "--filter ball=" + q(write_green_ball(dir).string()) + " --cache " + q(dir / "cache") +
                   " --source video:" + q(dir / "clip.avi") + " --detections - --quiet",
               dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto lines = json_lines(r.out);
  ASSERT_EQ(lines.size(), 12u);
  for (int i = 0; i < 12; ++i) {
    const auto& blobs = lines[i]["filters"]["ball"]["left"]["blobs"];
    ASSERT_EQ(blobs.size(), 1u) << i;
    EXPECT_NEAR(blobs[0]["cx"].get<double>(), 30 + 8 * i, 1.5) << i;  // the ball moves 8 px a frame
    EXPECT_NEAR(blobs[0]["cy"].get<double>(), 60, 1.5);
    EXPECT_NEAR(lines[i]["timestamp"].get<double>(), i / 25.0, 1e-3);
  }
}

TEST(IcvRunSources, RecordingReadsBackAsADataDumperSource) {
  ICV_REQUIRE_DATASET(ppm, "yarp-datadumper-sample/icub_cam_left");
  ICV_REQUIRE_DATASET(png, "yarp-datadumper-sample/icub_cam_left_png");
  TempDir dir;
  const std::string filter =
      "--filter ball=" + q(write_green_ball(dir).string()) + " --cache " + q(dir / "cache");
  const auto first =
      run_tool("icv-run",
               filter + " --left datadumper:" + q(ppm.string()) + " --right datadumper:" + q(png.string()) +
                   " --record " + q(dir / "rec") + " --detections - --quiet",
               dir);
  ASSERT_EQ(first.status, 0) << first.err;
  const auto again = run_tool("icv-run",
                              filter + " --left datadumper:" + q(dir / "rec/left") +
                                  " --right datadumper:" + q(dir / "rec/right") + " --detections - --quiet",
                              dir);
  ASSERT_EQ(again.status, 0) << again.err;
  const auto a = json_lines(first.out), b = json_lines(again.out);
  ASSERT_EQ(a.size(), 5u);
  ASSERT_EQ(b.size(), a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i]["eyes"]["left"]["sequence"], b[i]["eyes"]["left"]["sequence"]);
    EXPECT_NEAR(a[i]["timestamp"].get<double>(), b[i]["timestamp"].get<double>(), 1e-6);
    for (const char* eye : {"left", "right"}) {
      EXPECT_EQ(a[i]["filters"]["ball"][eye]["blobs"], b[i]["filters"]["ball"][eye]["blobs"]);
    }
  }
  // The detections as Bottles, one line a frame, in the dataDumper layout.
  const std::string log = icv_test::slurp(dir / "rec/detections/data.log");
  EXPECT_EQ(icv_test::count_lines(log), 5);
  EXPECT_NE(log.find("((name ball) (left ("), std::string::npos) << log;
  EXPECT_NE(icv_test::slurp(dir / "rec/detections/info.log").find("Type: Bottle;"), std::string::npos);
}

}  // namespace
