// What every command-line tool shares: exit codes, one-line errors, and terminal progress.
#pragma once

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>

#include "cgpip/dataset.hpp"
#include "cgpip/json_reader.hpp"
#include "cgpip/version.hpp"
#include "icv/base/writable.hpp"
#include "flag_names.hpp"  // beside this file: some tests include it by its path

namespace icv_tools {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;  // the run itself failed (not the user's input)
inline constexpr int kExitUsage = 2;    // bad flags or bad input files

inline bool stderr_is_terminal() { return ::isatty(STDERR_FILENO) == 1; }

// Runs a tool's body, mapping errors to one line on stderr and the exit codes above; an error
// about a library setting names the flag that set it (`flags`).
inline int run_tool(const std::string& tool, CLI::App& app, int argc, char** argv,
                    const std::function<int()>& body, const FlagNames& flags = {}) {
  app.set_version_flag("--version", std::string(tool) + " " + cgpip::kVersion);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << tool << ": " << e.what() << " (see --help)\n";
    return kExitUsage;
  }
  try {
    return body();
  } catch (const icv::SettingError& e) {
    std::cerr << tool << ": " << flags.message(e) << "\n";
    return kExitUsage;
  } catch (const cgpip::InputError& e) {
    std::cerr << tool << ": " << e.what() << "\n";
    return kExitUsage;
  } catch (const nlohmann::json::exception& e) {
    // A last resort: every reader checks through cgpip::JsonValue, so this is a check missed; the
    // input is still at fault, and the file is the JSON file read last.
    const std::string& file = cgpip::last_json_file_read();
    std::cerr << tool << ": " << (file.empty() ? std::string("a JSON input") : file)
              << ": unexpected JSON content (" << e.what() << ")\n";
    return kExitUsage;
  } catch (const cv::Exception& e) {
    std::cerr << tool << ": OpenCV error: " << e.err << "\n";
    return kExitFailure;
  } catch (const std::exception& e) {
    std::cerr << tool << ": " << e.what() << "\n";
    return kExitFailure;
  }
}

// Fail early, before any work, when an output could not be written later (icv/base/writable.hpp);
// the tools pass the flag's name.
using icv::require_writable_dir;
using icv::require_writable_file;

}  // namespace icv_tools
