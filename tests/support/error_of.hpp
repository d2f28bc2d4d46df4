// The message of the icv::InputError a reader throws, for the JSON tests' expectations.
#pragma once

#include <icv/base/error.hpp>
#include <string>

namespace icv_test {

// What `read` throws as icv::InputError ("" when it does not throw).
template <typename F>
std::string error_of(F&& read) {
  try {
    read();
  } catch (const icv::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace icv_test
