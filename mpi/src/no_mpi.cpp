// A build without MPI: --mpi is an input error that says so.
#include <cgpip/dataset.hpp>

#include "icv/mpi/session.hpp"

namespace icv::mpi {

bool available() { return false; }

std::unique_ptr<Session> open_session(int&, char**&) {
  throw icv::SettingError(
      {icv::Setting{"mpi"}, ": this build has no MPI (install libopenmpi-dev, `make deps`, and rebuild)"});
}

std::string first_error(cgpip::ProcessGroup& group, const std::string& mine) {
  for (const std::string& e : group.all_gather(mine))
    if (!e.empty()) return e;
  return {};
}

}  // namespace icv::mpi
