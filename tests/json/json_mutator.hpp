// Mutants of a valid JSON document for property tests of the readers: a value of another type, a
// field removed or added, a huge, negative or fractional number, deep nesting, a very long array.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

namespace icv_test {

class JsonMutator {
 public:
  explicit JsonMutator(std::uint64_t seed) : rng_(seed) {}

  // `valid` with one to three places changed.
  nlohmann::json mutate(const nlohmann::json& valid) {
    nlohmann::json doc = valid;
    deep_added_ = false;
    const int changes = 1 + pick(3);
    for (int c = 0; c < changes; ++c) mutate_one(doc);
    return doc;
  }

 private:
  int pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng_); }

  // Every value's JSON pointer, the root included, down to a depth below any real document's (so
  // that a deep nest added by an earlier mutation costs nothing more).
  static void pointers(const nlohmann::json& j, const nlohmann::json::json_pointer& at,
                       std::vector<nlohmann::json::json_pointer>& out, int depth = 0) {
    out.push_back(at);
    if (depth >= 12) return;
    if (j.is_object()) {
      for (const auto& [key, value] : j.items()) pointers(value, at / key, out, depth + 1);
    } else if (j.is_array()) {
      for (std::size_t i = 0; i < j.size(); ++i) pointers(j[i], at / i, out, depth + 1);
    }
  }

  nlohmann::json other_value(const nlohmann::json& old) {
    static const nlohmann::json kValues = nlohmann::json::parse(R"([
      -1, 0, 1, 2, 3.5, -0.5, 1e12, -1e12, 1e300, -1e300, 1e9, 4294967296, 18446744073709551615,
      -9223372036854775808, "", "x", "cgpip-genome", "rbf", true, false, null, [], {}, [1, 2, 3],
      ["a", "b"], {"a": 1}, [[1, 2], [3, 4]]])");
    switch (pick(4)) {
      case 0:
        if (old.is_number()) {
          const double v = old.get<double>();
          const double variants[] = {-v, v * 1e9, v + 0.5, -v - 1, v * 1e300};
          return variants[pick(5)];
        }
        [[fallthrough]];
      case 1:
        if (old.is_string()) return old.get<std::string>() + std::string(pick(2) ? 1 : 5000, 'z');
        [[fallthrough]];
      default:
        return kValues[static_cast<std::size_t>(pick(static_cast<int>(kValues.size())))];
    }
  }

  // Parsed from text: the parser is iterative and linear, nesting by hand copies at every level.
  static nlohmann::json deep(int depth) {
    const auto n = static_cast<std::size_t>(depth);
    return nlohmann::json::parse(std::string(n, '[') + "1" + std::string(n, ']'));
  }

  void mutate_one(nlohmann::json& doc) {
    std::vector<nlohmann::json::json_pointer> all;
    pointers(doc, nlohmann::json::json_pointer(), all);
    const auto at = all[static_cast<std::size_t>(pick(static_cast<int>(all.size())))];
    nlohmann::json& target = doc[at];
    switch (pick(10)) {
      case 0:  // remove it from its object or array
        if (!at.empty()) {
          nlohmann::json& parent = doc[at.parent_pointer()];
          if (parent.is_object()) {
            parent.erase(at.back());
          } else {
            parent.erase(static_cast<std::size_t>(std::stoul(at.back())));
          }
          return;
        }
        [[fallthrough]];
      case 1:  // an extra field
        if (target.is_object()) {
          target[pick(2) ? "extra_field" : "nodes"] = other_value(nullptr);
          return;
        }
        [[fallthrough]];
      case 2:  // a very long array: an element repeated, or numbers
        if (target.is_array()) {
          // Not copies of a deep nest added before: 3000 of them would only cost time.
          const nlohmann::json element = target.empty() || deep_added_ ? nlohmann::json(7) : target[0];
          for (int i = 0; i < 3000; ++i) target.push_back(element);
          return;
        }
        [[fallthrough]];
      case 3:  // deep nesting
        if (pick(3) == 0) {
          target = deep(1000 + pick(2000));
          deep_added_ = true;
          return;
        }
        [[fallthrough]];
      default:
        target = other_value(target);
    }
  }

  std::mt19937_64 rng_;
  bool deep_added_ = false;
};

}  // namespace icv_test
