// Compiling emitted code in the tests with the system compiler and the build tree's flags.
#pragma once

#include <string>
#include <vector>

#include "tool_runner.hpp"

namespace icv_test {

// Compiles `sources` (in parallel, one compiler process each) and links them into `program` with
// the flags of the build tree; warnings are errors (emitted code must compile warning-free).
// Returns 0 on success, else the first failing compiler's exit status; the output is in `log`.
inline int compile_emitted(const std::vector<std::string>& sources, const std::string& program,
                           const TempDir& scratch, std::string& log) {
  const std::string cxx = std::string("'") + ICV_CXX +
                          "' -std=c++20 -O2 -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Werror " +
                          ICV_EMIT_CFLAGS;
  std::string parallel, objects;
  for (std::size_t i = 0; i < sources.size(); ++i) {
    const std::string obj = scratch / ("emitted" + std::to_string(i) + ".o");
    parallel += "( " + cxx + " -c '" + sources[i] + "' -o '" + obj + "' >'" + obj + ".log' 2>&1; echo $? >'" +
                obj + ".rc' ) & ";
    objects += " '" + obj + "'";
  }
  const int raw = std::system((parallel + "wait").c_str());
  log.clear();
  int status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128;
  for (std::size_t i = 0; i < sources.size(); ++i) {
    const std::string obj = scratch / ("emitted" + std::to_string(i) + ".o");
    log += sources[i] + ":\n" + slurp(obj + ".log");
    const std::string rc = slurp(obj + ".rc");
    if (status == 0 && (rc.empty() || std::stoi(rc) != 0)) status = rc.empty() ? 1 : std::stoi(rc);
  }
  if (status != 0) return status;
  const std::string out = scratch / ".link.log";
  const std::string link =
      "'" + std::string(ICV_CXX) + "'" + objects + " -o '" + program + "' " + ICV_EMIT_LDFLAGS;
  const int linked = std::system((link + " >'" + out + "' 2>&1").c_str());
  log += link + "\n" + slurp(out);
  return WIFEXITED(linked) ? WEXITSTATUS(linked) : 128;
}

}  // namespace icv_test
