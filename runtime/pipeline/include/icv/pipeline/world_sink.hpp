// icv-run's world-model sink: the localisation stage's positions, in frame order, into a
// world::WorldModel; every change as a JSON line, and mirrored into remote world models.
#pragma once

#include <chrono>
#include <functional>
#include <icv/pipeline/pipeline.hpp>
#include <icv/world/remote_world.hpp>
#include <icv/world/world_model.hpp>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace icv {

struct WorldSinkConfig {
  std::string file;  // JSON lines (docs/icv-run.md), "-" for stdout, "" for none
  world::Options options;
  std::vector<std::unique_ptr<world::RemoteWorld>> remotes;
  std::vector<std::string> filter_names;        // the objects' names
  std::function<void(const std::string&)> log;  // remote failures; may be empty
};

// One line an event: {"time", "frame", "event": created|updated|outlier|reacquired|lost,
// "object": world::to_json(...)}; an outlier line also has "observation": [x, y, z]. At the end,
// one {"event": "final", "objects": [...]} line with every record (and, with remotes,
// "remote_failures": {REMOTE: N}). A remote that fails (unreachable, a refused command) never stops
// the run: the failure is counted, and logged once a minute at most for each remote and object;
// the update is tried again with the object's next change.
std::unique_ptr<Sink> make_world_sink(WorldSinkConfig config);

}  // namespace icv
