// Quick measurements of the link (not a test): datagram sizes, bytes/s at 60 Hz with and
// without default thumbnails (a synthetic 160x120 JPEG), and command round trip on
// loopback with 60 Hz telemetry flowing.
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <thread>

#include "pingpose/protocol/link.hpp"

namespace pp = pingpose::protocol;

namespace {

class AcceptAll final : public pp::CommandHandler {
 public:
  pp::Ack handle(const pp::Command&, const pp::Sender&) override { return pp::Ack::accepted(); }
  std::string configYaml() override { return "x: 1\n"; }
};

class CountBytes final : public pp::DatagramFilter {
 public:
  std::atomic<std::uint64_t> bytes{0}, datagrams{0};
  void send(std::span<const std::uint8_t> d, const pp::Endpoint& to,
            const pp::EmitFn& emit) override {
    bytes += d.size();
    ++datagrams;
    emit(d, to);
  }
};

// A camera-like frame: grey room, black board, four orange balls, sensor noise; downscaled.
std::vector<std::uint8_t> syntheticThumbnail(int quality) {
  cv::Mat frame(480, 640, CV_8UC3, cv::Scalar(120, 125, 130));
  cv::rectangle(frame, {0, 300}, {640, 480}, cv::Scalar(80, 90, 100), cv::FILLED);
  cv::rectangle(frame, {220, 90}, {420, 390}, cv::Scalar(20, 20, 20), cv::FILLED);
  for (auto c :
       {cv::Point(300, 120), cv::Point(340, 200), cv::Point(300, 280), cv::Point(400, 330)})
    cv::circle(frame, c, 12, cv::Scalar(20, 110, 240), cv::FILLED, cv::LINE_AA);
  cv::Mat noise(frame.size(), CV_8UC3);
  cv::randn(noise, 0, 6);
  frame += noise;
  cv::Mat small;
  cv::resize(frame, small, {160, 120}, 0, 0, cv::INTER_AREA);
  std::vector<std::uint8_t> jpeg;
  cv::imencode(".jpg", small, jpeg, {cv::IMWRITE_JPEG_QUALITY, quality});
  return jpeg;
}

pp::StateMessage sampleState(bool truth) {
  pp::StateMessage s;
  s.flight_state = pp::FlightState::kHovering;
  s.position_m = {1.6, 0, 0.8};
  if (truth) s.truth = pp::StateMessage::Truth{};
  return s;
}

}  // namespace

int main() {
  pp::Key key{};
  for (std::size_t i = 0; i < key.size(); ++i) key[i] = static_cast<std::uint8_t>(i * 7 + 1);
  {
    pp::Signer s(key, 1);
    std::vector<std::uint8_t> buf(pp::kMaxDatagramBytes);
    std::printf("state datagram: %zu bytes (with truth), %zu bytes (without)\n",
                s.seal(sampleState(true), 1, buf), s.seal(sampleState(false), 2, buf));
    std::printf("heartbeat datagram: %zu bytes\n", s.seal(pp::Heartbeat{}, 3, buf));
  }
  for (int q : {50, 70, 80, 90})
    std::printf("synthetic 160x120 JPEG, quality %d: %zu bytes\n", q, syntheticThumbnail(q).size());

  // Bytes/s: one simulated second of traffic to one ground station, counted at the sender.
  boost::asio::io_context io;
  AcceptAll handler;
  pp::AgentLinkConfig acfg;
  acfg.listen_host = "127.0.0.1";
  acfg.listen_port = 0;
  pp::ManualClock clock;
  pp::AgentLink agent(io, acfg, key, handler, clock);
  if (auto e = agent.open()) return std::fprintf(stderr, "%s\n", e->c_str()), 1;
  pp::GroundLinkConfig gcfg;
  gcfg.agent_port = agent.localPort();
  pp::GroundLink gs(io, gcfg, key, clock);
  if (auto e = gs.open()) return std::fprintf(stderr, "%s\n", e->c_str()), 1;
  io.run_one_for(std::chrono::milliseconds(200));
  for (bool truth : {false, true}) {
    for (int quality : {0, 80}) {
      CountBytes count;
      agent.setSendFilter(&count);
      pp::Thumbnail thumb{0, 160, 120,
                          quality ? syntheticThumbnail(quality) : std::vector<std::uint8_t>{}};
      for (int frame = 0; frame < 600; ++frame) {  // 10 s at 60 Hz
        clock.advance(std::chrono::microseconds(16667));
        agent.sendState(sampleState(truth));
        if (frame % 60 == 0) agent.sendHeartbeat({});
        if (quality && frame % 6 == 0) agent.sendThumbnail(thumb);
        if (frame % 30 == 0) gs.tick();
        while (io.poll()) {
        }
      }
      agent.setSendFilter(nullptr);
      std::printf("60 Hz state%s%s: %.0f B/s, %.1f datagrams/s\n", truth ? " with truth" : "",
                  quality ? " + 10 Hz thumbnails (q80)" : "",
                  static_cast<double>(count.bytes) / 10.0,
                  static_cast<double>(count.datagrams) / 10.0);
    }
  }

  // Round trip: agent io on its own thread, telemetry from a "camera" thread at 60 Hz.
  boost::asio::io_context agent_io;
  auto guard = boost::asio::make_work_guard(agent_io);
  pp::AgentLink live(agent_io, acfg, key, handler);
  if (auto e = live.open()) return std::fprintf(stderr, "%s\n", e->c_str()), 1;
  std::thread agent_thread([&] { agent_io.run(); });
  std::atomic<bool> stop{false};
  std::thread camera([&] {
    auto next = std::chrono::steady_clock::now();
    while (!stop) {
      next += std::chrono::microseconds(16667);
      std::this_thread::sleep_until(next);
      live.sendState(sampleState(true));
    }
  });
  boost::asio::io_context gs_io;
  pp::GroundLinkConfig lcfg;
  lcfg.agent_port = live.localPort();
  pp::GroundLink client(gs_io, lcfg, key);
  if (auto e = client.open()) return std::fprintf(stderr, "%s\n", e->c_str()), 1;
  std::uint64_t states = 0;
  client.onState([&](const pp::StateMessage&) { ++states; });
  std::vector<double> rtt_ms;
  for (int i = 0; i < 2000; ++i) {
    bool done = false;
    const auto t0 = std::chrono::steady_clock::now();
    client.sendCommand(pp::HoldCmd{}, [&](const std::optional<pp::Ack>&) { done = true; });
    while (!done) {
      gs_io.run_one_for(std::chrono::milliseconds(50));
      client.tick();
    }
    rtt_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    if (i % 4 == 0)
      std::this_thread::sleep_for(std::chrono::milliseconds(3));  // spread over frames
  }
  stop = true;
  camera.join();
  guard.reset();
  agent_io.stop();
  agent_thread.join();
  std::sort(rtt_ms.begin(), rtt_ms.end());
  auto pct = [&](double p) { return rtt_ms[static_cast<std::size_t>(p * (rtt_ms.size() - 1))]; };
  std::printf(
      "command round trip (%zu commands, %llu state messages meanwhile): p50 %.3f ms, "
      "p99 %.3f ms, max %.3f ms\n",
      rtt_ms.size(), static_cast<unsigned long long>(states), pct(0.5), pct(0.99), rtt_ms.back());
  return 0;
}
