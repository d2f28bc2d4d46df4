// A hand-written colour filter for the red ball of the icv-sim scenes (teacher.json, table.json,
// sweep.json): red minus the larger of green and blue, above 60. Used by tests/perf/run_sim_bench.sh with
// `icv-run --filter ball=datasets/sim/scenes/RedBall.cpp`.
#include <icv/icimage.hpp>

struct RedBall : icv::icFilter {
  icv::icImage runFilter() override {
    return InputImages[Red].sub(InputImages[Green].max(InputImages[Blue])).threshold(60.0f);
  }
};
