// What `icv-sim` writes (docs/sim.md): DIR/left and DIR/right (dataDumper image recordings),
// DIR/head and DIR/torso (dataDumper Bottle recordings of the encoders, degrees, state port order),
// DIR/truth.jsonl (a line a frame), DIR/masks/OBJECT/{left,right}/NNNNNNNN.png, DIR/icubEyes.ini,
// DIR/scene.json; in teacher mode also a CSV of rows like the Leitner data's. Everything is written
// into a temporary folder beside DIR and renamed when complete.
#pragma once

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "icv/sim/simulator.hpp"

namespace icv::sim {

struct OutputOptions {
  std::filesystem::path out;
  std::optional<std::filesystem::path> teacher_csv;
  double teacher_noise_px = 0.0;  // Gaussian noise on the teacher rows' blob centres
  // The teacher rows' blob centres: the mask's centroid (what a blob detector finds; a ball's is
  // pushed outwards by perspective, up to a pixel) or the projection of the object's centre.
  enum class Centres { centroid, projected } teacher_centres = Centres::centroid;
  std::function<void(int done, int total)> progress;  // after each frame, in order; may be empty
  // Encoder recordings at this rate, between the frames (Simulator::encoder_stream); absent: one
  // reading at each frame's instant.
  std::optional<double> encoder_rate_hz;
  // The image recordings' stamps are this many seconds later than the instant each image shows
  // (a camera's exposure and readout); truth.jsonl and the encoders keep the true instants.
  double camera_latency_s = 0.0;
};

// Throws icv::InputError naming the flag unless the outputs can be written: --out must not
// exist or be an empty folder, in an existing folder; the teacher CSV's folder must exist.
void check_output(const OutputOptions& options);

struct OutputSummary {
  int frames = 0;
  int teacher_rows = 0;
  std::vector<int> frames_seen;  // per object: frames in which both eyes see some of it
};

// Renders every frame of `sim` and writes it all. Nothing appears at --out unless it all worked.
OutputSummary write_output(const Simulator& sim, const OutputOptions& options);

// One truth.jsonl record.
nlohmann::json truth_json(const FrameTruth& truth, const Scene& scene);

// The cameras as an icubEyes.ini that read_icub_eyes_ini reads back to the same values.
std::string icub_eyes_ini(const geometry::StereoCalibration& cameras);

// The teacher CSV: the header, and a frame's row (blob centres = the exact mask centroids, or the
// projected centres, plus Gaussian noise of `noise_px` seeded by `seed` and the frame; encoders as
// reported; the target in millimetres in the root frame).
std::string teacher_header();
std::string teacher_row(const FrameTruth& truth, int object, double noise_px, std::uint64_t seed,
                        OutputOptions::Centres centres = OutputOptions::Centres::centroid);

}  // namespace icv::sim
