// The ranks of MPI_COMM_WORLD as a cgpip::ProcessGroup (Open MPI or any MPI-3 library).
#include "icv/mpi/session.hpp"

#include <mpi.h>
#include <unistd.h>

#include <array>
#include <cgpip/dataset.hpp>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <optional>
#include <stdexcept>
#include <vector>

#include "peer_watch.hpp"

namespace icv::mpi {

namespace {

void check(int code, const char* what) {
  if (code == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int length = 0;
  MPI_Error_string(code, text, &length);
  // A collective fails when a rank is gone: say so, in one line.
  throw std::runtime_error(std::string("MPI ") + what + " failed (a rank died or the job is broken): " +
                           std::string(text, static_cast<std::size_t>(length)));
}

// MPI_Init_thread / MPI_Finalize.
class Environment {
 public:
  Environment(int& argc, char**& argv) {
    int provided = 0;
    if (MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
      throw std::runtime_error("MPI failed to start");
  }
  ~Environment() {
    int finalized = 0;
    MPI_Finalized(&finalized);
    if (!finalized) MPI_Finalize();
  }
  Environment(const Environment&) = delete;
  Environment& operator=(const Environment&) = delete;
};

// A duplicate of MPI_COMM_WORLD whose errors are returned as codes: the tool reports them.
class Communicator {
 public:
  Communicator() {
    check(MPI_Comm_dup(MPI_COMM_WORLD, &comm_), "Comm_dup");
    check(MPI_Comm_set_errhandler(comm_, MPI_ERRORS_RETURN), "Comm_set_errhandler");
  }
  ~Communicator() {
    if (comm_ != MPI_COMM_NULL) MPI_Comm_free(&comm_);
  }
  Communicator(const Communicator&) = delete;
  Communicator& operator=(const Communicator&) = delete;
  MPI_Comm get() const { return comm_; }

 private:
  MPI_Comm comm_ = MPI_COMM_NULL;
};

// Where every rank runs, by rank: its host name and pid (one all-gather at the start, not counted
// in the traffic).
struct Whereabouts {
  std::array<char, 256> host{};
  long long pid = 0;
};

std::vector<Whereabouts> gather_whereabouts(MPI_Comm comm, int size) {
  Whereabouts mine;
  gethostname(mine.host.data(), mine.host.size() - 1);
  mine.pid = static_cast<long long>(getpid());
  std::vector<Whereabouts> all(static_cast<std::size_t>(size));
  check(MPI_Allgather(&mine, sizeof mine, MPI_BYTE, all.data(), sizeof mine, MPI_BYTE, comm), "Allgather");
  return all;
}

class MpiSession final : public Session {
 public:
  MpiSession(int& argc, char**& argv) : environment_(argc, argv) {
    check(MPI_Comm_rank(comm_.get(), &rank_), "Comm_rank");
    check(MPI_Comm_size(comm_.get(), &size_), "Comm_size");
    const std::string tool = argc > 0 ? std::filesystem::path(argv[0]).filename().string() : "icv";
    const std::vector<Whereabouts> all = gather_whereabouts(comm_.get(), size_);
    Places places;
    for (const Whereabouts& w : all)
      places.push_back("pid " + std::to_string(w.pid) + " on " + w.host.data());
    const std::string rank0_host = all.front().host.data();
    links_ = open_links(comm_.get(), rank_, size_, rank0_host,
                        rank0_host == all[static_cast<std::size_t>(rank_)].host.data());
    watch_.emplace(tool, rank_, std::move(places), links_);
  }
  ~MpiSession() override {
    // A normal end: stop watching, then tell the other ranks, so that this rank's exit is no alarm.
    watch_.reset();
    say_goodbye(links_);
  }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  long long bytes_sent() const override { return bytes_sent_; }

  Traffic traffic() const override { return {collectives_, bytes_sent_, seconds_}; }

  std::vector<std::string> all_gather(const std::string& mine) override {
    const double start = MPI_Wtime();
    if (mine.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
      throw std::runtime_error("MPI message too large");
    const int length = static_cast<int>(mine.size());
    std::vector<int> lengths(static_cast<std::size_t>(size_));
    check(MPI_Allgather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, comm_.get()), "Allgather");
    std::vector<int> offsets(lengths.size());
    long long total = 0;
    for (std::size_t r = 0; r < lengths.size(); ++r) {
      offsets[r] = static_cast<int>(total);
      total += lengths[r];
    }
    if (total > std::numeric_limits<int>::max()) throw std::runtime_error("MPI messages too large");
    std::string all(static_cast<std::size_t>(total), '\0');
    check(MPI_Allgatherv(mine.data(), length, MPI_CHAR, all.data(), lengths.data(), offsets.data(), MPI_CHAR,
                         comm_.get()),
          "Allgatherv");
    bytes_sent_ += static_cast<long long>(sizeof length) + length;
    ++collectives_;
    seconds_ += MPI_Wtime() - start;
    std::vector<std::string> out;
    out.reserve(lengths.size());
    for (std::size_t r = 0; r < lengths.size(); ++r)
      out.emplace_back(all, static_cast<std::size_t>(offsets[r]), static_cast<std::size_t>(lengths[r]));
    return out;
  }

  [[noreturn]] void abort(int code) override {
    MPI_Abort(MPI_COMM_WORLD, code);
    std::abort();  // MPI_Abort does not return; in case an implementation does
  }

 private:
  std::vector<Link> links_;  // closed after MPI_Finalize, when no rank watches them any more
  Environment environment_;  // first in, last out of MPI
  Communicator comm_;
  int rank_ = 0;
  int size_ = 1;
  long long bytes_sent_ = 0;
  long long collectives_ = 0;
  double seconds_ = 0.0;
  std::optional<PeerWatch> watch_;
};

}  // namespace

bool available() { return true; }

std::unique_ptr<Session> open_session(int& argc, char**& argv) {
  return std::make_unique<MpiSession>(argc, argv);
}

std::string first_error(cgpip::ProcessGroup& group, const std::string& mine) {
  for (const std::string& e : group.all_gather(mine))
    if (!e.empty()) return e;
  return {};
}

}  // namespace icv::mpi
