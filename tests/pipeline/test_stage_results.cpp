// Typed stage results: what the localisation stage and the gaze sink hand on is a struct, written
// once to JSON in the form the output lines have always had, and read directly by the sinks and
// the gaze port.
#include <gtest/gtest.h>

#include <icv/hw/yarp/gaze_commands.hpp>

#include "icv/pipeline/gaze_port.hpp"
#include "icv/pipeline/gaze_sink.hpp"
#include "icv/pipeline/sinks.hpp"

namespace {

// The localisation stage's typed result is written once, by the detection writer, in the form the
// detection lines have always had.
TEST(StageResults, PositionsAreWrittenAsTheDetectionLinesHaveThem) {
  icv::ObjectPosition located;
  located.point = cv::Point3d(0.25, -0.5, 1.0);
  located.frame = "root";
  located.source = "triangulated";
  located.residual_m = 0.125;
  located.left_px = cv::Point2d(10.5, 20.0);
  located.right_px = cv::Point2d(8.0, 20.25);
  located.joint_speed_dps = 1.5;
  EXPECT_EQ(icv::position_json(located).dump(),
            R"({"frame":"root","joint_speed_dps":1.5,"left_px":[10.5,20.0],"residual_m":0.125,)"
            R"("right_px":[8.0,20.25],"source":"triangulated","x":0.25,"y":-0.5,"z":1.0})");
  icv::ObjectPosition missing;
  missing.reason = "no blob in the left eye";
  EXPECT_EQ(icv::position_json(missing).dump(), R"({"position":null,"reason":"no blob in the left eye"})");

  icv::FrameData frame;
  frame.localisation.emplace();
  (*frame.localisation)["cup"] = located;
  (*frame.localisation)["box"] = missing;
  const auto line = icv::detections_json(frame, {});
  EXPECT_EQ(line["localisation"]["cup"], icv::position_json(located));
  EXPECT_EQ(line["localisation"]["box"], icv::position_json(missing));
  EXPECT_FALSE(icv::detections_json(icv::FrameData{}, {}).contains("localisation"))
      << "no localisation stage, no key";
}

TEST(StageResults, GazeTargetsAreWrittenAsTheGazeLinesHaveThem) {
  icv::GazeTarget salient;
  salient.pixel = cv::Point2d(12.5, 7.25);
  salient.saliency = 0.75f;
  salient.fresh = true;
  EXPECT_EQ(
      icv::gaze_target_json(salient).dump(),
      R"({"eye":"left","new":true,"pixel":[12.5,7.25],"point":null,"saliency":0.75,"source":"saliency"})");
  icv::GazeTarget object;
  object.source = icv::GazeTarget::Source::object;
  object.name = "cup";
  object.pixel = cv::Point2d(3.0, 4.0);
  object.point = cv::Point3d(0.5, 0.25, -1.0);
  EXPECT_EQ(
      icv::gaze_target_json(object).dump(),
      R"({"eye":"left","name":"cup","new":false,"pixel":[3.0,4.0],"point":[0.5,0.25,-1.0],"source":"object"})");
}

TEST(StageResults, TheGazePortSendsNewTargetsAndTrackedObjects) {
  namespace y = icv::hw::yarp;
  icv::GazeTarget held;
  held.pixel = cv::Point2d(12.5, 7.25);
  EXPECT_FALSE(icv::gaze_command(held, 1.0)) << "a held saliency target is not sent again";
  held.fresh = true;
  const auto mono = icv::gaze_command(held, 0.8);
  ASSERT_TRUE(mono);
  EXPECT_EQ(mono->kind, icv::GazeCommand::Kind::mono);
  EXPECT_EQ(mono->bottle, y::gaze_mono_bottle("left", 12.5, 7.25, 0.8));
  icv::GazeTarget tracked;
  tracked.source = icv::GazeTarget::Source::object;
  tracked.point = cv::Point3d(0.5, 0.25, -1.0);
  const auto xd = icv::gaze_command(tracked, 1.0);
  ASSERT_TRUE(xd) << "a tracked object is sent every frame";
  EXPECT_EQ(xd->kind, icv::GazeCommand::Kind::xd);
  EXPECT_EQ(xd->bottle, y::gaze_xd_bottle(0.5, 0.25, -1.0));
}

}  // namespace
