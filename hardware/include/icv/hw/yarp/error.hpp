// Errors and input limits shared by every YARP decoder (see ../shared/docs/yarp-protocol.md).
//
// Every length a peer puts on the wire is checked against Limits before anything is allocated
// for it; malformed input throws ProtocolError naming the reason and the offset. A decoder never
// reads out of bounds, whatever the bytes.
#pragma once

#include <cstddef>
#include <stdexcept>

namespace icv::hw::yarp {

// Malformed or over-limit input: the connection that sent it should be closed (with the reason
// logged); the process goes on.
class ProtocolError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Well-formed input this codec does not handle, e.g. an image of pixel code "yuvc": the message
// can be skipped and the connection kept.
class UnsupportedFormat : public ProtocolError {
 public:
  using ProtocolError::ProtocolError;
};

struct Limits {
  std::size_t max_message = std::size_t{64} << 20;  // payload bytes of one message (or ack)
  std::size_t max_string = std::size_t{16} << 20;   // one string, port-command text or text line
  std::size_t max_blob = std::size_t{64} << 20;     // one blob (image pixels)
  std::size_t max_list_items = 1'000'000;           // items of one list or dict
  std::size_t max_depth = 64;                       // nesting of lists and dicts, top level = 1
  std::size_t max_name = 1000;                      // sender port name (YARP itself caps it at 1000)
};

}  // namespace icv::hw::yarp
