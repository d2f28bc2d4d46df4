// A random icv-sim scene for the autolearn tests: 5 objects on the wooden table at 640x480, written
// to `dir`/sim (left/, right/, masks/, truth.jsonl, scene.json).
#pragma once

#include <string>

#include "tool_runner.hpp"

namespace icv_test {

inline ToolResult simulate_random_scene(const TempDir& dir, int seed, int frames) {
  return run_tool("icv-sim",
                  "--objects 5 --frames " + std::to_string(frames) + " --seed " + std::to_string(seed) +
                      " --image-size 640x480 --out '" + (dir / "sim") + "' --quiet",
                  dir);
}

}  // namespace icv_test
