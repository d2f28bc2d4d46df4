// The processes that run one search together (MPI ranks on a cluster). The engine sees them only
// through this interface, so that it and a build without MPI do not depend on an MPI library.
#pragma once

#include <string>
#include <vector>

namespace cgpip {

class ProcessGroup {
 public:
  virtual ~ProcessGroup() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // A collective: every process gives its bytes and gets every process's, in rank order. Throws
  // std::runtime_error when the group is broken (a process died).
  virtual std::vector<std::string> all_gather(const std::string& mine) = 0;
  // Bytes sent by this process through all_gather so far (for the benchmarks).
  virtual long long bytes_sent() const = 0;
};

// The islands [begin, end) that process `rank` of `size` runs: contiguous blocks, the first
// `islands % size` processes one more, so that every island count splits the same way.
struct IslandRange {
  int begin = 0;
  int end = 0;
};
inline IslandRange island_range(int islands, int rank, int size) {
  const int share = islands / size, extra = islands % size;
  const int begin = rank * share + (rank < extra ? rank : extra);
  return {begin, begin + share + (rank < extra ? 1 : 0)};
}

}  // namespace cgpip
