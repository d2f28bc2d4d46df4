// Helpers of the YARP codec tests: the wire samples in ../shared, the hex dump of the loopback
// session reassembled into TCP streams, and feeding a StreamDecoder in random-sized chunks.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <random>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "icv/hw/yarp/stream.hpp"
#include "test_support.hpp"

namespace yarp_test {

using Bytes = std::vector<std::uint8_t>;

inline constexpr const char* kWireSample = "yarp-wire-sample";

inline Bytes read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

inline Bytes bytes_of(std::string_view text) { return Bytes(text.begin(), text.end()); }

// One direction of one TCP connection of the capture, e.g. "40748 -> 10010".
struct Stream {
  std::string from, to;
  Bytes bytes;
  bool truncated = false;  // the dump left bytes out ("... (N more bytes)")
  int connection = 0;      // both directions of a connection share it, counted from SYNs
};

// Parses loopback-session.decoded.txt: "[  8.4628] 40748 -> 10010  155 bytes" then hex lines
// "    000000  59 41 0a ...  |YA....RP|". A connection's two SYNs open its two streams.
inline std::vector<Stream> parse_session(const std::filesystem::path& path) {
  struct Pair {
    int connection = 0;
    int syns = 0;
  };
  std::ifstream in(path);
  std::vector<Stream> streams;
  std::map<std::string, std::size_t> current;  // "a -> b" -> index in streams
  std::map<std::string, Pair> pairs;           // "a b" (sorted) -> its latest connection
  int connections = 0;
  Stream* open = nullptr;
  std::size_t announced = 0, got = 0;
  bool cut = false;
  auto check_segment = [&] {
    if (open && !cut && got != announced) {
      ADD_FAILURE() << "a segment of " << announced << " bytes has " << got;
    }
    open = nullptr;
  };
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("[", 0) == 0) {
      check_segment();
      std::istringstream fields(line.substr(line.find(']') + 1));
      std::string from, arrow, to, what;
      fields >> from >> arrow >> to >> what;
      const std::string key = from + " -> " + to;
      if (what == "SYN") {
        Pair& p = pairs[from < to ? from + " " + to : to + " " + from];
        if (p.syns == 0 || p.syns == 2) p = {++connections, 0};
        ++p.syns;
        streams.push_back({from, to, {}, false, p.connection});
        current[key] = streams.size() - 1;
      } else if (what != "FIN" && what != "RST") {
        announced = std::stoul(what);
        got = 0;
        cut = false;
        open = &streams.at(current.at(key));
      }
      continue;
    }
    if (!open) continue;
    if (line.find("more bytes") != std::string::npos) {
      open->truncated = cut = true;
      continue;
    }
    std::istringstream hex(line);
    std::string offset, token;
    hex >> offset;
    while (hex >> token && token[0] != '|') {
      open->bytes.push_back(static_cast<std::uint8_t>(std::stoul(token, nullptr, 16)));
      ++got;
    }
  }
  check_segment();
  return streams;
}

struct Event {
  icv::hw::yarp::StreamDecoder::Event kind;
  std::int32_t number = 0;
  std::string text;  // sender or line
  Bytes payload;
};

// Feeds `bytes` in chunks of 1..max_chunk bytes (chosen by `seed`) and collects the events.
inline std::vector<Event> decode_chunked(icv::hw::yarp::StreamDecoder& d, std::span<const std::uint8_t> bytes,
                                         unsigned seed, std::size_t max_chunk = 64) {
  using E = icv::hw::yarp::StreamDecoder::Event;
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::size_t> size(1, max_chunk);
  std::vector<Event> events;
  std::size_t pos = 0;
  while (pos < bytes.size()) {
    std::span<const std::uint8_t> chunk = bytes.subspan(pos, std::min(size(rng), bytes.size() - pos));
    pos += chunk.size();
    while (!chunk.empty()) {
      chunk = chunk.subspan(d.feed(chunk));
      switch (d.event()) {
        case E::none:
          break;
        case E::handshake:
          events.push_back({d.event(), 0, d.sender(), {}});
          break;
        case E::reply:
          events.push_back({d.event(), d.number(), std::string(d.line()), {}});
          break;
        case E::ack:
          events.push_back({d.event(), d.number(), {}, {}});
          break;
        case E::line:
          events.push_back({d.event(), 0, std::string(d.line()), {}});
          break;
        case E::message:
          events.push_back({d.event(), 0, {}, Bytes(d.payload().begin(), d.payload().end())});
          break;
      }
    }
  }
  return events;
}

}  // namespace yarp_test
