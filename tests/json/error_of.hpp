// The message of the cgpip::InputError a reader throws, for the JSON tests' expectations.
#pragma once

#include <cgpip/dataset.hpp>
#include <string>

namespace icv_test {

// What `read` throws as cgpip::InputError ("" when it does not throw).
template <typename F>
std::string error_of(F&& read) {
  try {
    read();
  } catch (const cgpip::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace icv_test
