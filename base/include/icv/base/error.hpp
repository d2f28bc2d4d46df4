// The error every library throws for input a user can fix: a bad file, a bad value. The message
// names the file or the value and the problem; tools print what() (adding the flag's name where
// the value came from one) and exit 2.
#pragma once

#include <stdexcept>

namespace icv {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace icv
