// Checks that an output can be written, made before any work so that a run never fails at its end
// for want of a folder.
#pragma once

#include <string>

#include "icv/base/error.hpp"

namespace icv {

// Throws InputError "WHAT 'FILE': ..." when `file` could not be written later (a folder, a missing
// or read-only parent folder). `what` names where the file came from (a flag, a setting).
void require_writable_file(const std::string& file, const std::string& what);
// Throws InputError "WHAT 'DIR': ..." when `dir` is not a writable folder; creates it when its
// parent exists.
void require_writable_dir(const std::string& dir, const std::string& what);

}  // namespace icv
