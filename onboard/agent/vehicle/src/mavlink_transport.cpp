#include "pingpose/agent/mavlink_transport.hpp"

#include <array>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>
#include <boost/asio/serial_port.hpp>
#include <boost/asio/write.hpp>
#include <deque>
#include <vector>

namespace pingpose::agent {
namespace {

namespace asio = boost::asio;
using asio::ip::udp;

// Datagrams larger than a MAVLink 2 frame are not MAVLink; one buffer holds any UDP payload.
constexpr std::size_t kDatagramMax = 65536;
// Bytes queued for a slow serial port beyond this are dropped (a 921600 baud link moves
// ~90 kB/s; half a second of backlog is stale set-points).
constexpr std::size_t kSerialQueueMax = 48 * 1024;

class UdpTransport final : public MavlinkTransport {
 public:
  explicit UdpTransport(const MavlinkUrl& url)
      : socket_(io_), listen_(url.kind == MavlinkUrl::Kind::kUdpListen) {}

  std::optional<std::string> open(const MavlinkUrl& url) {
    boost::system::error_code ec;
    udp::resolver resolver(io_);
    auto results = resolver.resolve(url.address.host, std::to_string(url.address.port),
                                    udp::resolver::numeric_service, ec);
    if (ec || results.empty()) return "cannot resolve '" + url.address.host + "': " + ec.message();
    const udp::endpoint ep = results.begin()->endpoint();
    socket_.open(ep.protocol(), ec);
    if (ec) return "cannot open a UDP socket: " + ec.message();
    if (listen_) {
      socket_.set_option(udp::socket::reuse_address(true), ec);
      socket_.bind(ep, ec);
      if (ec) return "cannot listen on " + formatHostPort(url.address) + ": " + ec.message();
    } else {
      remote_ = ep;
      have_remote_ = true;
    }
    socket_.non_blocking(true, ec);
    if (ec) return "cannot make the UDP socket non-blocking: " + ec.message();
    HostPort shown = url.address;
    if (listen_) shown.port = socket_.local_endpoint(ec).port();  // port 0: the one picked
    describe_ = (listen_ ? "udp-listen:" : "udp:") + formatHostPort(shown);
    buffer_.resize(kDatagramMax);
    return std::nullopt;
  }

  std::size_t poll(const std::function<void(std::span<const std::uint8_t>)>& on_bytes,
                   std::size_t max_bytes) override {
    std::size_t taken = 0;
    while (taken < max_bytes) {
      udp::endpoint from;
      boost::system::error_code ec;
      const std::size_t n = socket_.receive_from(asio::buffer(buffer_), from, 0, ec);
      if (ec == asio::error::would_block || ec == asio::error::try_again) break;
      if (ec) {
        // ICMP port unreachable from an earlier send surfaces here on Linux: not fatal.
        ++stats_.read_errors;
        if (ec == asio::error::connection_refused) continue;
        break;
      }
      sender_ = from;
      stats_.bytes_in += n;
      taken += n;
      on_bytes({buffer_.data(), n});
    }
    return taken;
  }

  void send(std::span<const std::uint8_t> bytes) override {
    if (!have_remote_) {
      stats_.send_dropped += bytes.size();
      return;
    }
    boost::system::error_code ec;
    const std::size_t n = socket_.send_to(asio::buffer(bytes.data(), bytes.size()), remote_, 0, ec);
    if (ec || n != bytes.size())
      stats_.send_dropped += bytes.size();
    else
      stats_.bytes_out += n;
  }

  void acceptSenderAsPeer() override {
    if (!listen_) return;
    remote_ = sender_;
    have_remote_ = true;
  }

  std::string peer() const override {
    if (!have_remote_) return {};
    return formatHostPort({remote_.address().to_string(), remote_.port()});
  }
  std::string describe() const override { return describe_; }
  const TransportStats& stats() const override { return stats_; }
  bool datagrams() const override { return true; }
  std::uint16_t localPort() const override {
    boost::system::error_code ec;
    const auto ep = socket_.local_endpoint(ec);
    return ec ? 0 : ep.port();
  }

 private:
  asio::io_context io_;
  udp::socket socket_;
  bool listen_;
  udp::endpoint remote_;
  udp::endpoint sender_;  // of the datagram being delivered
  bool have_remote_ = false;
  std::vector<std::uint8_t> buffer_;
  std::string describe_;
  TransportStats stats_;
};

// The serial port through Asio's reactor: a read and a write are kept outstanding and
// poll() runs whichever completed, so nothing here waits on the device.
class SerialTransport final : public MavlinkTransport {
 public:
  SerialTransport() : port_(io_) {}

  std::optional<std::string> open(const MavlinkUrl& url) {
    boost::system::error_code ec;
    port_.open(url.device, ec);
    if (ec) return "cannot open " + url.device + ": " + ec.message();
    port_.set_option(asio::serial_port::baud_rate(static_cast<unsigned>(url.baud)), ec);
    if (ec)
      return url.device + ": cannot set " + std::to_string(url.baud) + " baud: " + ec.message();
    port_.set_option(asio::serial_port::character_size(8), ec);
    port_.set_option(asio::serial_port::parity(asio::serial_port::parity::none), ec);
    port_.set_option(asio::serial_port::stop_bits(asio::serial_port::stop_bits::one), ec);
    port_.set_option(asio::serial_port::flow_control(asio::serial_port::flow_control::none), ec);
    if (ec) return url.device + ": cannot set 8N1 without flow control: " + ec.message();
    describe_ = "serial:" + url.device + ":" + std::to_string(url.baud);
    startRead();
    return std::nullopt;
  }

  std::size_t poll(const std::function<void(std::span<const std::uint8_t>)>& on_bytes,
                   std::size_t max_bytes) override {
    on_bytes_ = &on_bytes;
    taken_ = 0;
    max_ = max_bytes;
    io_.restart();
    while (taken_ < max_ && io_.poll_one() > 0) {
    }
    on_bytes_ = nullptr;
    return taken_;
  }

  void send(std::span<const std::uint8_t> bytes) override {
    if (queued_ + bytes.size() > kSerialQueueMax || !port_.is_open()) {
      stats_.send_dropped += bytes.size();
      return;
    }
    queue_.emplace_back(bytes.begin(), bytes.end());
    queued_ += bytes.size();
    if (!writing_) startWrite();
  }

  std::string peer() const override { return describe_; }
  std::string describe() const override { return describe_; }
  const TransportStats& stats() const override { return stats_; }

 private:
  void startRead() {
    port_.async_read_some(
        asio::buffer(read_buf_), [this](boost::system::error_code ec, std::size_t n) {
          if (ec) {
            ++stats_.read_errors;
            return;  // the device is gone (unplugged): the heartbeat timeout reports it
          }
          stats_.bytes_in += n;
          taken_ += n;
          if (on_bytes_) (*on_bytes_)({read_buf_.data(), n});
          startRead();
        });
  }
  void startWrite() {
    writing_ = true;
    asio::async_write(port_, asio::buffer(queue_.front()),
                      [this](boost::system::error_code ec, std::size_t n) {
                        queued_ -= queue_.front().size();
                        queue_.pop_front();
                        if (ec)
                          ++stats_.read_errors;
                        else
                          stats_.bytes_out += n;
                        writing_ = false;
                        if (!ec && !queue_.empty()) startWrite();
                      });
  }

  asio::io_context io_;
  asio::serial_port port_;
  std::array<std::uint8_t, 4096> read_buf_{};
  std::deque<std::vector<std::uint8_t>> queue_;
  std::size_t queued_ = 0;
  bool writing_ = false;
  const std::function<void(std::span<const std::uint8_t>)>* on_bytes_ = nullptr;
  std::size_t taken_ = 0, max_ = 0;
  std::string describe_;
  TransportStats stats_;
};

}  // namespace

Result<std::unique_ptr<MavlinkTransport>> openMavlinkTransport(const MavlinkUrl& url) {
  using R = Result<std::unique_ptr<MavlinkTransport>>;
  if (url.kind == MavlinkUrl::Kind::kSerial) {
    auto t = std::make_unique<SerialTransport>();
    if (auto e = t->open(url)) return R::failure("vehicle.mavlink.url: " + *e);
    return R(std::unique_ptr<MavlinkTransport>(std::move(t)));
  }
  auto t = std::make_unique<UdpTransport>(url);
  if (auto e = t->open(url)) return R::failure("vehicle.mavlink.url: " + *e);
  return R(std::unique_ptr<MavlinkTransport>(std::move(t)));
}

}  // namespace pingpose::agent
