#pragma once
// The byte pipe to a flight controller: a serial port or a UDP socket (Boost.Asio), never
// blocking the caller. Received bytes are taken by poll(); send() queues and returns.
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>

#include "pingpose/agent/mavlink_options.hpp"
#include "pingpose/common/result.hpp"

namespace pingpose::agent {

struct TransportStats {
  std::uint64_t bytes_in = 0, bytes_out = 0;
  std::uint64_t send_dropped = 0;  // bytes dropped: the device could not take them in time
  std::uint64_t read_errors = 0;
};

class MavlinkTransport {
 public:
  virtual ~MavlinkTransport() = default;
  // Calls on_bytes for what has arrived (a UDP datagram, or a chunk of the serial stream),
  // at most max_bytes in all, without waiting; returns the bytes taken.
  virtual std::size_t poll(const std::function<void(std::span<const std::uint8_t>)>& on_bytes,
                           std::size_t max_bytes = 256 * 1024) = 0;
  // Queues bytes (one whole MAVLink frame or several) for sending; on UDP one datagram.
  // Dropped and counted when the peer is unknown yet (udp-listen before the first datagram)
  // or the device's queue is full.
  virtual void send(std::span<const std::uint8_t> bytes) = 0;
  // udp-listen: replies go to the sender of a datagram the caller vouched for with
  // acceptSenderAsPeer() (inside poll()'s callback: the datagram being delivered), so that
  // junk from elsewhere cannot take the link over. Empty before one.
  virtual std::string peer() const = 0;
  virtual void acceptSenderAsPeer() {}
  virtual std::string describe() const = 0;
  virtual const TransportStats& stats() const = 0;
  // true: poll() delivers whole datagrams (UDP), so a frame never continues in the next one.
  virtual bool datagrams() const { return false; }
  // The local UDP port (udp-listen with port 0 picks one); 0 for serial.
  virtual std::uint16_t localPort() const { return 0; }
};

// Opens the device or socket the URL names; the error names it and why.
Result<std::unique_ptr<MavlinkTransport>> openMavlinkTransport(const MavlinkUrl& url);

}  // namespace pingpose::agent
