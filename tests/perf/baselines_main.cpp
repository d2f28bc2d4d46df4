// cgpip-baselines: the pixel-classifier baselines of the quality benchmark on vosvs-ycb-robot.
// Per object, frames are ranked by foreground fraction (descending); ranks 1 and 3 train, the
// other frames test -- the same split the CGP-IP quality benchmark uses.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cgpip/baselines.hpp"
#include "cgpip/dataset.hpp"
#include "common/cli.hpp"

namespace fs = std::filesystem;

namespace {

struct Frame {
  std::string frame;
  double fg_frac = 0.0;
};

struct ObjectSplit {
  std::string object;
  std::vector<std::string> train, test;
};

std::vector<std::string> split_tabs(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  std::string cell;
  while (std::getline(s, cell, '\t')) out.push_back(cell);
  return out;
}

// Reads index.tsv and applies the benchmark split. Throws cgpip::InputError.
std::vector<ObjectSplit> read_splits(const fs::path& index) {
  std::ifstream in(index);
  if (!in) throw cgpip::InputError("'" + index.string() + "': cannot open");
  std::string line;
  if (!std::getline(in, line)) throw cgpip::InputError("'" + index.string() + "': empty");
  const auto header = split_tabs(line);
  auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw cgpip::InputError("'" + index.string() + "': no column " + name);
    return static_cast<std::size_t>(it - header.begin());
  };
  const std::size_t c_obj = column("object_dir"), c_frame = column("frame"), c_frac = column("fg_frac_640");
  std::vector<std::string> order;  // objects in file order
  std::map<std::string, std::vector<Frame>> frames;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const auto cells = split_tabs(line);
    if (cells.size() < header.size()) {
      throw cgpip::InputError("'" + index.string() + "': short row '" + line + "'");
    }
    if (!frames.count(cells[c_obj])) order.push_back(cells[c_obj]);
    frames[cells[c_obj]].push_back({cells[c_frame], std::stod(cells[c_frac])});
  }
  std::vector<ObjectSplit> out;
  for (const auto& object : order) {
    auto f = frames[object];
    std::stable_sort(f.begin(), f.end(),
                     [](const Frame& a, const Frame& b) { return a.fg_frac > b.fg_frac; });
    if (f.size() < 4) throw cgpip::InputError(object + ": needs at least 4 frames");
    ObjectSplit s{object, {}, {}};
    for (std::size_t rank = 1; rank <= f.size(); ++rank) {
      (rank == 1 || rank == 3 ? s.train : s.test).push_back(f[rank - 1].frame);
    }
    out.push_back(s);
  }
  return out;
}

std::vector<cgpip::PairPath> pairs_for(const fs::path& root, const std::string& object,
                                       const std::vector<std::string>& frames) {
  std::vector<cgpip::PairPath> out;
  for (const auto& f : frames) {
    out.push_back({root / object / "images" / f, root / object / "masks_640x480" / f});
  }
  return out;
}

nlohmann::json counts_json(const cgpip::Counts& c) {
  return {{"tp", c.tp}, {"fp", c.fp}, {"tn", c.tn}, {"fn", c.fn}};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Pixel-classifier baselines (Otsu, channel box, random forest) on vosvs-ycb-robot"};
  std::string shared, only_object;
  int max_side = 320;
  bool as_json = false;
  app.add_option("--shared", shared, "The shared/ folder (holds datasets/vosvs-ycb-robot)")->required();
  app.add_option("--object", only_object, "Only this object folder, e.g. gl_gelatin_box");
  app.add_option("--max-side", max_side, "Working scale: longer image side in pixels")
      ->check(CLI::Range(16, 4096));
  app.add_flag("--json", as_json, "Print JSON instead of a table");
  return icv_tools::run_tool("cgpip-baselines", app, argc, argv, [&]() -> int {
    const fs::path root = fs::path(shared) / "datasets" / "vosvs-ycb-robot";
    auto splits = read_splits(root / "index.tsv");
    if (!only_object.empty()) {
      std::erase_if(splits, [&](const ObjectSplit& s) { return s.object != only_object; });
      if (splits.empty()) throw cgpip::InputError("--object " + only_object + ": not in index.tsv");
    }
    nlohmann::json report = {{"dataset", "vosvs-ycb-robot"}, {"max_side", max_side}};
    std::map<std::string, std::vector<double>> test_mccs;
    std::vector<std::string> names;
    if (!as_json) {
      std::printf("%-22s %-14s %9s %9s %7s  %s\n", "object", "baseline", "train_mcc", "test_mcc", "seconds",
                  "learned");
    }
    for (const auto& s : splits) {
      const auto train = cgpip::load_pairs(pairs_for(root, s.object, s.train), max_side);
      const auto test = cgpip::load_pairs(pairs_for(root, s.object, s.test), max_side);
      const auto results = cgpip::run_baselines(train, test);
      nlohmann::json entry = {{"object", s.object},
                              {"train_frames", s.train},
                              {"test_frames", s.test},
                              {"baselines", nlohmann::json::array()}};
      for (const auto& r : results) {
        if (!test_mccs.count(r.name)) names.push_back(r.name);
        test_mccs[r.name].push_back(r.test_mcc);
        entry["baselines"].push_back({{"name", r.name},
                                      {"detail", r.detail},
                                      {"train_mcc", r.train_mcc},
                                      {"test_mcc", r.test_mcc},
                                      {"train", counts_json(r.train)},
                                      {"test", counts_json(r.test)},
                                      {"seconds", r.seconds}});
        if (!as_json) {
          std::printf("%-22s %-14s %9.3f %9.3f %7.2f  %s\n", s.object.c_str(), r.name.c_str(), r.train_mcc,
                      r.test_mcc, r.seconds, r.detail.c_str());
          std::fflush(stdout);
        }
      }
      report["objects"].push_back(entry);
    }
    nlohmann::json means = nlohmann::json::object();
    for (const auto& name : names) {
      const auto& v = test_mccs[name];
      double sum = 0.0;
      for (double x : v) sum += x;
      means[name] = sum / static_cast<double>(v.size());
      if (!as_json)
        std::printf("%-22s %-14s %9s %9.3f\n", "(mean)", name.c_str(), "",
                    sum / static_cast<double>(v.size()));
    }
    report["mean_test_mcc"] = means;
    if (as_json) std::cout << report.dump(2) << "\n";
    return icv_tools::kExitOk;
  });
}
