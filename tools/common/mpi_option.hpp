// --mpi for a tool's main: MPI for the life of main when the flag is given, only rank 0 speaking.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <icv/mpi/session.hpp>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <string_view>

#include "common/cli.hpp"

namespace icv_tools {

class MpiOption {
 public:
  // MPI starts before the flags are parsed, so that a bad flag is told by rank 0 alone; a build
  // without MPI keeps the reason for body() to report as a usage error.
  MpiOption(int& argc, char**& argv) {
    for (int i = 1; i < argc; ++i)
      if (std::string_view(argv[i]) == "--mpi") asked_ = true;
    if (!asked_) return;
    try {
      session_ = icv::mpi::open_session(argc, argv);
    } catch (const icv::SettingError& e) {
      unavailable_ = FlagNames{}.message(e);
      return;
    } catch (const cgpip::InputError& e) {
      unavailable_ = e.what();
      return;
    }
    if (session_->rank() != 0) muted_ = std::cerr.rdbuf(sink_.rdbuf());
  }
  ~MpiOption() {
    if (muted_) std::cerr.rdbuf(muted_);
  }
  MpiOption(const MpiOption&) = delete;
  MpiOption& operator=(const MpiOption&) = delete;

  void add_to(CLI::App& app) {
    app.add_flag("--mpi", flag_,
                 "Run under mpirun/srun: the work is spread over the ranks, rank 0 writes the outputs");
  }
  // Throws InputError when --mpi was asked for and the build has none.
  void require() const {
    if (!unavailable_.empty()) throw cgpip::InputError(unavailable_);
  }
  cgpip::ProcessGroup* group() const { return session_.get(); }
  const icv::mpi::Session* session() const { return session_.get(); }
  bool writes() const { return !session_ || session_->rank() == 0; }

  // Runs the checks on every rank; when any rank fails, every rank throws the first failure (by
  // rank) as an InputError, so that all exit 2 together and rank 0 tells it.
  // An error about a library setting names the flag that set it (`flags`).
  void agree(const std::function<void()>& checks, const FlagNames& flags = {}) const {
    std::string error;
    try {
      checks();
    } catch (const icv::SettingError& e) {
      if (!session_) throw;
      error = flags.message(e);
    } catch (const cgpip::InputError& e) {
      if (!session_) throw;
      error = e.what();
      if (error.empty()) error = "bad input";
    }
    if (!session_) return;
    const std::string first = icv::mpi::first_error(*session_, error);
    if (!first.empty()) throw cgpip::InputError(first);
  }

  // Marks `code` as the outcome every rank agreed on (a failed gate, say): finish() passes it on.
  int agreed(int code) {
    agreed_ = true;
    return code;
  }

  // A run that failed on one rank alone (not a usage error all agreed on) ends the whole job, so
  // that no rank waits for ever in a collective.
  int finish(int code) const {
    if (session_ && session_->size() > 1 && !agreed_ && code != kExitOk && code != kExitUsage) {
      if (muted_) {
        // This rank's own error, which rank 0 has not seen.
        std::cerr.rdbuf(muted_);
        std::string line = sink_.str();
        if (const auto nl = line.find_last_of('\n', line.size() - 2);
            nl != std::string::npos && line.size() > 1)
          line = line.substr(nl + 1);
        std::cerr << "rank " << session_->rank() << ": " << line << std::flush;
      }
      session_->abort(code);
    }
    return code;
  }

 private:
  bool asked_ = false;
  bool flag_ = false;
  bool agreed_ = false;
  std::string unavailable_;
  std::unique_ptr<icv::mpi::Session> session_;
  std::ostringstream sink_;
  std::streambuf* muted_ = nullptr;
};

}  // namespace icv_tools
