// The island search over a cgpip::ProcessGroup (issue 16) without MPI: "ranks" are threads of
// this process that meet in an all-gather, so the engine's side of --mpi is checked in the unit
// tests (and under the sanitizers); tests/mpi runs the tools under mpirun.
#include <gtest/gtest.h>

#include <barrier>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "cgpip/evolve.hpp"
#include "test_support.hpp"

namespace {

// A small scene: a red box on a noisy table under a light gradient, with a grey box and small red
// speckles as distractors, so that no single channel threshold is perfect.
std::vector<cgpip::LabelledImage> synthetic_pairs(int count) {
  std::vector<cgpip::LabelledImage> out;
  cv::RNG rng(5);
  for (int i = 0; i < count; ++i) {
    cv::Mat image(48, 64, CV_8UC3);
    rng.fill(image, cv::RNG::UNIFORM, cv::Scalar::all(60), cv::Scalar::all(120));
    cv::Mat mask = cv::Mat::zeros(image.size(), CV_8U);
    const cv::Rect box(8 + 10 * i, 10 + 3 * i, 18, 14);
    cv::rectangle(image, box, cv::Scalar(40, 40, 200), cv::FILLED);
    cv::rectangle(mask, box, cv::Scalar(255), cv::FILLED);
    cv::rectangle(image, cv::Rect(40 - 8 * i, 30, 12, 10), cv::Scalar(150, 150, 150), cv::FILLED);
    for (int k = 0; k < 6; ++k) {
      cv::circle(image, cv::Point(rng.uniform(0, 64), rng.uniform(0, 48)), 1, cv::Scalar(50, 50, 190),
                 cv::FILLED);
    }
    for (int x = 0; x < image.cols; ++x) {
      image.col(x) += cv::Scalar::all(x);  // light from the right
    }
    cv::Mat noise(image.size(), CV_8UC3);
    rng.fill(noise, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(40));
    image += noise;
    out.push_back({image, mask, "synthetic" + std::to_string(i)});
  }
  return out;
}

// Ranks as threads: all_gather() waits for every rank's bytes.
class ThreadGroup {
 public:
  explicit ThreadGroup(int size) : slots_(static_cast<std::size_t>(size)), barrier_(size) {}
  class Rank final : public cgpip::ProcessGroup {
   public:
    Rank(ThreadGroup& group, int rank) : group_(group), rank_(rank) {}
    int rank() const override { return rank_; }
    int size() const override { return static_cast<int>(group_.slots_.size()); }
    long long bytes_sent() const override { return bytes_; }
    std::vector<std::string> all_gather(const std::string& mine) override {
      group_.slots_[static_cast<std::size_t>(rank_)] = mine;
      bytes_ += static_cast<long long>(mine.size());
      group_.barrier_.arrive_and_wait();
      std::vector<std::string> all = group_.slots_;
      group_.barrier_.arrive_and_wait();  // nobody writes the next round before all have read
      return all;
    }

   private:
    ThreadGroup& group_;
    int rank_;
    long long bytes_ = 0;
  };

 private:
  std::vector<std::string> slots_;
  std::barrier<> barrier_;
};

cgpip::EvolveConfig config(std::int64_t max_evals) {
  cgpip::EvolveConfig c;
  c.nodes = 20;
  c.islands = 5;
  c.threads = 1;
  c.max_evals = max_evals;
  c.seed = 11;
  return c;
}

struct Outcome {
  cgpip::Genome best;
  double fitness = 0.0;
  std::int64_t evaluations = 0;
  std::int64_t generations = 0;
  nlohmann::json checkpoint;
};

// Runs the same search on `ranks` threads; every rank's outcome.
std::vector<Outcome> run_on(int ranks, const cgpip::TrainingSet& set, std::int64_t max_evals,
                            const nlohmann::json* resume = nullptr) {
  ThreadGroup group(ranks);
  std::vector<Outcome> out(static_cast<std::size_t>(ranks));
  std::vector<std::thread> threads;
  for (int r = 0; r < ranks; ++r) {
    threads.emplace_back([&, r] {
      ThreadGroup::Rank rank(group, r);
      cgpip::EvolveConfig c = config(max_evals);
      c.group = &rank;
      cgpip::Evolution e(set, c);
      if (resume) e.restore(*resume, "resume");
      e.run(nullptr);
      out[static_cast<std::size_t>(r)] = {e.best(), e.best_evaluation().fitness, e.stats().evaluations,
                                          e.generation(), e.checkpoint()};
    });
  }
  for (auto& t : threads) t.join();
  return out;
}

TEST(ProcessGroup, IslandRangesCoverEveryIslandOnce) {
  for (int islands = 1; islands <= 9; ++islands) {
    for (int size = 1; size <= 6; ++size) {
      int next = 0;
      for (int r = 0; r < size; ++r) {
        const cgpip::IslandRange range = cgpip::island_range(islands, r, size);
        EXPECT_EQ(range.begin, next);
        EXPECT_LE(range.end - range.begin, islands / size + 1);
        next = range.end;
      }
      EXPECT_EQ(next, islands);
    }
  }
}

TEST(ProcessGroup, TheSameSearchOnAnyNumberOfRanksAsInOneProcess) {
  const auto set = cgpip::make_training_set(synthetic_pairs(2), {}, 11);
  cgpip::Evolution alone(set, config(1205));
  alone.run(nullptr);
  for (const int ranks : {1, 2, 3, 7}) {  // 7: more ranks than islands
    for (const Outcome& o : run_on(ranks, set, 1205)) {
      EXPECT_EQ(o.best, alone.best()) << ranks;
      EXPECT_EQ(o.fitness, alone.best_evaluation().fitness) << ranks;
      EXPECT_EQ(o.evaluations, alone.stats().evaluations) << ranks;
      EXPECT_EQ(o.generations, alone.generation()) << ranks;
      nlohmann::json a = o.checkpoint, b = alone.checkpoint();
      a.erase("elapsed");
      b.erase("elapsed");
      EXPECT_EQ(a, b) << ranks;  // every rank holds the whole search state
    }
  }
}

TEST(ProcessGroup, ResumesOnAnotherNumberOfRanks) {
  const auto set = cgpip::make_training_set(synthetic_pairs(2), {}, 11);
  cgpip::Evolution whole(set, config(2005));
  whole.run(nullptr);
  const nlohmann::json checkpoint = run_on(2, set, 1005).front().checkpoint;
  for (const Outcome& o : run_on(3, set, 2005, &checkpoint)) EXPECT_EQ(o.best, whole.best());
}

}  // namespace
