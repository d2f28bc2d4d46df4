// Internal to the port: one connection's entry in the port's table, with the one-message mailbox
// between write() and the connection's writer thread.
#pragma once

#include <sys/socket.h>

#include "icv/hw/yarp/port.hpp"

namespace icv::hw::yarp {

struct Port::Link {
  Route route;
  int fd = -1;  // the connection's socket, owned by its thread; only shut down from elsewhere
  const Canceller* cancel = nullptr;

  std::mutex m;
  std::condition_variable cv;
  Bytes pending;  // the newest message not yet taken by the writer (capacity reused)
  Bytes sending;  // the message being sent
  bool has_pending = false;
  bool busy = false;  // the writer holds `sending` until the reader has acknowledged it
  bool stop = false;
  std::atomic<bool> stop_seen{false};

  bool stopped() const { return stop_seen.load(std::memory_order_acquire); }

  // Ends the connection: the writer stops waiting and any blocked read or write wakes. Called
  // with the port's table locked, so the descriptor is still open.
  void stop_and_wake() {
    {
      std::lock_guard lock(m);
      stop = true;
    }
    stop_seen.store(true, std::memory_order_release);
    cv.notify_all();
    if (fd >= 0) ::shutdown(fd, SHUT_RDWR);
  }

  // Leaves `message` for the writer; false when it replaced one the writer had not taken yet.
  bool offer(std::span<const std::uint8_t> message) {
    bool replaced = false;
    {
      std::lock_guard lock(m);
      if (stop) return true;
      replaced = has_pending;
      // Room to spare: messages that grow by a few bytes (a longer envelope, another blob) reuse
      // the buffer instead of reallocating it every time.
      if (pending.capacity() < message.size()) pending.reserve(message.size() + message.size() / 8 + 256);
      pending.assign(message.begin(), message.end());
      has_pending = true;
    }
    // All: flush() may be waiting on the same variable as the writer.
    cv.notify_all();
    return !replaced;
  }

  // Waits for the next message and moves it to `sending`; false once the link is stopped.
  bool next_message() {
    std::unique_lock lock(m);
    cv.wait(lock, [&] { return has_pending || stop || (cancel && cancel->cancelled()); });
    if (stop || (cancel && cancel->cancelled())) return false;
    std::swap(pending, sending);
    has_pending = false;
    busy = true;
    return true;
  }

  // The writer is done with `sending` (sent and acknowledged).
  void sent() {
    {
      std::lock_guard lock(m);
      busy = false;
    }
    cv.notify_all();
  }

  // The writer has ended (the reader left or failed): nothing offered will be sent any more.
  void finish() {
    {
      std::lock_guard lock(m);
      stop = true;
      busy = false;
    }
    stop_seen.store(true, std::memory_order_release);
    cv.notify_all();
  }

  // Waits until every message offered so far is sent, or the link ended; false at the deadline.
  bool wait_idle(Deadline deadline) {
    std::unique_lock lock(m);
    return cv.wait_until(lock, deadline, [&] { return stop || (!has_pending && !busy); });
  }
};

}  // namespace icv::hw::yarp
