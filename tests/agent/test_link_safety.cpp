// Flight safety and link correctness through the real agent (runtime, flight manager, link
// server) on loopback in lockstep: latched stops, final acks, malformed commands, refusals with
// numbers, the visible envelope, drop counters and configuration versions.
#include <gtest/gtest.h>

#include <boost/asio/ip/udp.hpp>

#include "link_rig.hpp"
#include "pingpose/protocol/codec.hpp"

namespace pingpose::agent {
namespace {

namespace asio = boost::asio;
using protocol::Ack;
using protocol::AckStatus;

void ticks(Rig& rig, int n) {
  for (int i = 0; i < n; ++i) rig.tick();
}

void armAndTakeOff(Rig& rig) {
  ticks(rig, 30);
  auto arm = command(rig, protocol::ArmCmd{}, 300, false);
  ASSERT_TRUE(arm);
  ASSERT_EQ(arm->status, AckStatus::kAccepted) << arm->reason;
  auto up = command(rig, protocol::TakeOffCmd{0.8}, 60 * 20, true);
  ASSERT_TRUE(up);
  ASSERT_EQ(up->status, AckStatus::kDone)
      << up->reason << " " << rig.rt->agent().flight().lastTransitionReason();
}

TEST(LinkSafety, EmergencyStopLatchesUntilResetAndThenAFlightCompletes) {
  Rig rig(false);
  armAndTakeOff(rig);
  auto stop = command(rig, protocol::EmergencyStopCmd{}, 300, false);
  ASSERT_TRUE(stop);
  EXPECT_EQ(stop->status, AckStatus::kAccepted);
  ticks(rig, 120);  // the vehicle falls and the simulator reports the crash
  EXPECT_TRUE(rig.rt->sim()->vehicle().state().crashed);
  EXPECT_EQ(rig.state(), FlightState::kCrashed);
  auto arm = command(rig, protocol::ArmCmd{}, 300, false);
  ASSERT_TRUE(arm);
  EXPECT_EQ(arm->status, AckStatus::kRejected);
  EXPECT_NE(arm->reason.find("reset"), std::string::npos) << arm->reason;
  auto up = command(rig, protocol::TakeOffCmd{0.8}, 300, false);
  ASSERT_TRUE(up);
  EXPECT_EQ(up->status, AckStatus::kRejected);
  // A link loss and its return leave the latch alone (today it read "hovering" on the floor).
  rig.gs_alive = false;
  ticks(rig, 60 * 4);
  rig.gs_alive = true;
  ticks(rig, 60);
  EXPECT_EQ(rig.state(), FlightState::kCrashed);
  EXPECT_FALSE(rig.rt->agent().last().flight.command.motors_on);

  auto reset = command(rig, protocol::ResetCmd{}, 300, false);
  ASSERT_TRUE(reset);
  EXPECT_EQ(reset->status, AckStatus::kAccepted) << reset->reason;
  ticks(rig, 30);
  EXPECT_EQ(rig.state(), FlightState::kIdle);
  EXPECT_FALSE(rig.rt->sim()->vehicle().state().crashed);
  EXPECT_NEAR(rig.rt->sim()->vehicle().state().position_world_m.x(), 1.6, 1e-6);
  armAndTakeOff(rig);
  auto land = command(rig, protocol::LandCmd{}, 60 * 20, true);
  ASSERT_TRUE(land);
  EXPECT_EQ(land->status, AckStatus::kDone) << land->reason;
  EXPECT_FALSE(rig.rt->sim()->vehicle().state().crashed);
}

// The simulator's operator controls through the link, in lockstep: place (a reset at another
// pose, refused in flight), wind off (still air at once) and on again, a gust that pushes
// the hovering vehicle and is over after its duration; ranges are refused naming the argument.
TEST(LinkSafety, SimulatorControlsPlaceWindAndGust) {
  Rig rig(false);
  ticks(rig, 30);
  protocol::SimulatorCmd place{protocol::SimAction::kPlace, 2.0, 0.4, 3.0};
  auto placed = command(rig, place, 300, false);
  ASSERT_TRUE(placed);
  ASSERT_EQ(placed->status, AckStatus::kAccepted) << placed->reason;
  ticks(rig, 5);
  const auto& v = rig.rt->sim()->vehicle().state();
  EXPECT_NEAR(v.position_world_m.x(), 2.0, 1e-6);
  EXPECT_NEAR(v.position_world_m.y(), 0.4, 1e-6);
  EXPECT_EQ(rig.state(), FlightState::kIdle);
  protocol::SimulatorCmd far{protocol::SimAction::kPlace, 25.0, 0.0, 0.0};
  auto refused = command(rig, far, 300, false);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, AckStatus::kRejected);
  EXPECT_EQ(refused->reason, "simulator place x_m: 25 outside [-20, 20]");
  // Back at the start for the flight (the pattern is in view from there).
  ASSERT_EQ(command(rig, protocol::ResetCmd{}, 300, false)->status, AckStatus::kAccepted);
  ticks(rig, 5);

  // Wind off: still air from the next tick on.
  protocol::SimulatorCmd off{protocol::SimAction::kWindOff};
  ASSERT_EQ(command(rig, off, 300, false)->status, AckStatus::kAccepted);
  ticks(rig, 2);
  EXPECT_EQ(rig.rt->sim()->vehicle().state().wind_world_m_s.norm(), 0.0);
  EXPECT_FALSE(rig.rt->sim()->windOn());

  armAndTakeOff(rig);
  ticks(rig, 60);
  // In flight a place is refused like a reset.
  auto in_air = command(rig, place, 300, false);
  ASSERT_TRUE(in_air);
  EXPECT_EQ(in_air->status, AckStatus::kRejected);
  EXPECT_NE(in_air->reason.find("simulator place: reset refused"), std::string::npos)
      << in_air->reason;
  // A 3 m/s gust towards +Y for 1 s: the wind blows, the vehicle is pushed, then still air.
  protocol::SimulatorCmd gust;
  gust.action = protocol::SimAction::kGust;
  gust.speed_m_s = 3.0;
  gust.direction_rad = M_PI / 2;
  gust.duration_s = 1.0;
  const double y0 = rig.rt->sim()->vehicle().state().position_world_m.y();
  ASSERT_EQ(command(rig, gust, 300, false)->status, AckStatus::kAccepted);
  double peak_wind = 0, peak_dy = 0;
  for (int i = 0; i < 60; ++i) {
    rig.tick();
    const auto& s = rig.rt->sim()->vehicle().state();
    peak_wind = std::max(peak_wind, s.wind_world_m_s.y());
    peak_dy = std::max(peak_dy, s.position_world_m.y() - y0);
  }
  EXPECT_GT(peak_wind, 2.5);
  EXPECT_LE(peak_wind, 3.0 + 1e-9);
  EXPECT_GT(peak_dy, 0.01);
  ticks(rig, 10);
  EXPECT_EQ(rig.rt->sim()->vehicle().state().wind_world_m_s.norm(), 0.0);  // over
  protocol::SimulatorCmd too_strong = gust;
  too_strong.speed_m_s = 12;
  auto strong = command(rig, too_strong, 300, false);
  ASSERT_TRUE(strong);
  EXPECT_EQ(strong->reason, "simulator gust speed_m_s: 12 outside [0, 10]");
  // Wind on: the configured turbulence again.
  protocol::SimulatorCmd on{protocol::SimAction::kWindOn};
  ASSERT_EQ(command(rig, on, 300, false)->status, AckStatus::kAccepted);
  ticks(rig, 30);
  EXPECT_TRUE(rig.rt->sim()->windOn());
  EXPECT_GT(rig.rt->sim()->vehicle().state().wind_world_m_s.norm(), 0.0);
  EXPECT_EQ(rig.state(), FlightState::kHovering);
}

TEST(LinkSafety, LandInterruptedByHoldGetsItsFinalAckWithinOneSecond) {
  Rig rig(false);
  armAndTakeOff(rig);
  auto land = command(rig, protocol::LandCmd{}, 300, false);
  ASSERT_TRUE(land);
  ASSERT_EQ(land->status, AckStatus::kInProgress);
  const std::uint32_t land_id = land->command_id;
  std::optional<Ack> final_land;
  int at_tick = -1;
  ticks(rig, 30);
  auto hold = command(rig, protocol::HoldCmd{}, 300, false);
  ASSERT_TRUE(hold);
  EXPECT_EQ(hold->status, AckStatus::kAccepted) << hold->reason;
  rig.gs->onAnyAck([&](const Ack& a) {
    if (a.command_id == land_id && a.status != AckStatus::kInProgress && !final_land) {
      final_land = a;
      at_tick = rig.ticks;
    }
  });
  const int start = rig.ticks;
  for (int i = 0; i < 60 && !final_land; ++i) rig.tick();
  ASSERT_TRUE(final_land) << "no final ack for the land within 1 s";
  EXPECT_EQ(final_land->status, AckStatus::kRejected);
  EXPECT_EQ(final_land->reason, "superseded by hold");
  EXPECT_LE(at_tick - start, 60);
  EXPECT_EQ(rig.state(), FlightState::kHovering);
}

// A signed datagram from a socket of the test's own: header and tag are right (bound to the
// agent's session), the payload is whatever the test says.
struct RawStation {
  asio::ip::udp::socket socket;
  protocol::Key key;
  std::uint16_t sender = 0x4242;
  std::uint16_t sequence = 0;
  std::uint64_t last_stamp = 0;
  asio::ip::udp::endpoint agent;

  RawStation(Rig& rig) : socket(rig.io, asio::ip::udp::v4()), key(rig.key) {
    socket.bind(asio::ip::udp::endpoint(asio::ip::make_address("127.0.0.1"), 0));
    agent = asio::ip::udp::endpoint(asio::ip::make_address("127.0.0.1"), rig.server->port());
  }
  std::vector<std::uint8_t> datagram(protocol::MessageType type,
                                     const std::vector<std::uint8_t>& payload,
                                     std::optional<std::uint64_t> session) {
    std::vector<std::uint8_t> d = {protocol::kMagic, protocol::kProtocolVersion,
                                   static_cast<std::uint8_t>(type),
                                   static_cast<std::uint8_t>(session ? 1 : 0)};
    d.push_back(static_cast<std::uint8_t>(sender));
    d.push_back(static_cast<std::uint8_t>(sender >> 8));
    d.push_back(static_cast<std::uint8_t>(sequence));
    d.push_back(static_cast<std::uint8_t>(sequence >> 8));
    ++sequence;
    last_stamp = std::max(protocol::wallClockStamp10us(), last_stamp + 1);
    for (int i = 0; i < 6; ++i) d.push_back(static_cast<std::uint8_t>(last_stamp >> (8 * i)));
    d.insert(d.end(), payload.begin(), payload.end());
    const auto tag = protocol::computeTag(key, d, session);
    d.insert(d.end(), tag.begin(), tag.end());
    return d;
  }
  void send(const std::vector<std::uint8_t>& d) {
    socket.send_to(asio::buffer(d.data(), d.size()), agent);
  }
  // The next ack for command_id (bounded wait while the rig ticks).
  std::optional<Ack> ackFor(Rig& rig, std::uint32_t command_id) {
    protocol::Verifier verifier(key);
    socket.non_blocking(true);
    for (int i = 0; i < 120; ++i) {
      rig.tick();
      std::array<std::uint8_t, 2048> buf{};
      boost::system::error_code ec;
      asio::ip::udp::endpoint from;
      for (;;) {
        const std::size_t n = socket.receive_from(asio::buffer(buf), from, 0, ec);
        if (ec) break;
        auto v = verifier.open({buf.data(), n}, protocol::wallClockStamp10us());
        if (!v.datagram) continue;
        if (auto* a = std::get_if<Ack>(&v.datagram->message); a && a->command_id == command_id)
          return *a;
      }
    }
    return std::nullopt;
  }
};

std::vector<std::uint8_t> commandPayload(std::uint32_t id, std::uint8_t kind,
                                         const std::vector<std::uint8_t>& args) {
  std::vector<std::uint8_t> p;
  p.reserve(5 + args.size());
  for (int i = 0; i < 4; ++i) p.push_back(static_cast<std::uint8_t>(id >> (8 * i)));
  p.push_back(kind);
  for (std::uint8_t b : args) p.push_back(b);
  return p;
}

TEST(LinkSafety, EveryMalformedButSignedCommandIsRejectedNamingTheField) {
  Rig rig(false);
  ticks(rig, 10);
  RawStation raw(rig);
  const std::uint64_t session = rig.server->link().sessionId();
  struct Case {
    std::uint8_t kind;
    std::vector<std::uint8_t> args;
    const char* expect;
  };
  std::vector<std::uint8_t> gains(26, 0);
  gains[0] = 7;  // axis 7
  std::vector<std::uint8_t> flags(26, 0);
  flags[1] = 0x06;  // flag bits 1 and 2
  const std::vector<Case> cases = {
      {42, {}, "unknown command kind 42 (known: 1..14)"},
      {13, std::vector<std::uint8_t>(13, 0), "simulator: action = 0 outside [1, 4]"},
      {13, {2}, "simulator: arguments are 1 bytes, expected 13"},
      {3, {0, 0, 0}, "take_off: arguments are 3 bytes, expected 4"},
      {1, {9}, "arm: arguments are 1 bytes, expected 0"},
      {7, gains, "set_gains: axis = 7 outside [0, 3]"},
      {7, flags, "set_gains: flags = 0x06: only bit 0 (limits given) is defined"},
  };
  std::uint32_t id = 100;
  for (const auto& c : cases) {
    raw.send(
        raw.datagram(protocol::MessageType::kCommand, commandPayload(id, c.kind, c.args), session));
    auto ack = raw.ackFor(rig, id);
    ASSERT_TRUE(ack) << c.expect;
    EXPECT_EQ(ack->status, AckStatus::kRejected);
    EXPECT_EQ(ack->reason, c.expect);
    EXPECT_EQ(static_cast<std::uint8_t>(ack->kind), c.kind);
    ++id;
  }
  EXPECT_EQ(rig.state(), FlightState::kIdle);
  // A command not bound to this run is never executed, and gets no ack.
  raw.send(raw.datagram(protocol::MessageType::kCommand, commandPayload(id, 1, {}), std::nullopt));
  EXPECT_FALSE(raw.ackFor(rig, id));
  EXPECT_EQ(rig.state(), FlightState::kIdle);
  EXPECT_GE(rig.server->counters().droppedBy(protocol::DropReason::kUnbound), 1u);
}

TEST(LinkSafety, TakeOffAboveTheMaximumHeightIsRefusedWithTheNumbers) {
  Rig rig(false);
  ticks(rig, 30);
  ASSERT_EQ(command(rig, protocol::ArmCmd{}, 300, false)->status, AckStatus::kAccepted);
  auto r = command(rig, protocol::TakeOffCmd{2.7}, 300, false);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, AckStatus::kRejected);
  EXPECT_EQ(r->reason, "take_off: height_m = 2.7 outside [0.2, 2.5]");
}

TEST(LinkSafety, SetpointsAndLandingsThatLoseThePatternAreRefusedWithAReason) {
  Rig rig(false);
  armAndTakeOff(rig);
  ticks(rig, 120);
  for (const auto& sp : {protocol::SetSetpointCmd{1.4, 0.2, 1.0, kPi},
                         protocol::SetSetpointCmd{1.6, 0.0, 0.8, degToRad(160.0)}}) {
    auto r = command(rig, sp, 300, false);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, AckStatus::kRejected);
    EXPECT_NE(r->reason.find("set_setpoint refused: "), std::string::npos) << r->reason;
    EXPECT_NE(r->reason.find_first_of("0123456789"), std::string::npos) << r->reason;
  }
  // Fly to x 1.3 by small steps where allowed, then a landing there must be refused.
  auto to = command(rig, protocol::SetSetpointCmd{1.3, 0.0, 0.8, kPi}, 300, false);
  ASSERT_TRUE(to);
  if (to->status == AckStatus::kAccepted) {
    ticks(rig, 60 * 4);
    auto land = command(rig, protocol::LandCmd{}, 300, false);
    ASSERT_TRUE(land);
    EXPECT_EQ(land->status, AckStatus::kRejected);
    EXPECT_NE(land->reason.find("land from"), std::string::npos) << land->reason;
  } else {
    EXPECT_NE(to->reason.find("refused"), std::string::npos) << to->reason;
  }
  EXPECT_EQ(rig.state(), FlightState::kHovering);
}

TEST(LinkSafety, DropCountersReachTheGroundStationAndAnEvent) {
  Rig rig(false);
  ticks(rig, 10);
  RawStation raw(rig);
  protocol::Key other = rig.key;
  other[0] ^= 0xFF;
  raw.key = other;  // a station with the wrong key
  for (int i = 0; i < 5; ++i)
    raw.send(raw.datagram(protocol::MessageType::kHeartbeat, std::vector<std::uint8_t>(20, 0),
                          std::nullopt));
  std::vector<std::string> events;
  rig.gs->onEvent([&](const protocol::Event& e) { events.push_back(e.text); });
  bool stats_seen = false;
  for (int i = 0; i < 60 * 7 && !(stats_seen && !events.empty()); ++i) {
    rig.tick();
    const auto s = rig.gs->stats().agent_link_stats;
    const auto bad = static_cast<std::size_t>(protocol::DropReason::kBadTag) - 1;
    stats_seen = s && s->dropped.size() > bad && s->dropped[bad] == 5;
    std::erase_if(events, [](const std::string& t) { return t.find("link: dropped") != 0; });
  }
  EXPECT_TRUE(stats_seen);
  ASSERT_FALSE(events.empty());
  EXPECT_NE(events[0].find("bad_tag 5"), std::string::npos) << events[0];
  // Only one notice went back to that address in that second: no reflector.
  EXPECT_EQ(rig.server->counters().notices_sent, 1u);
}

TEST(LinkSafety, AGainChangeRaisesTheConfigurationVersionEveryStationSees) {
  Rig rig(false);
  ticks(rig, 70);
  ASSERT_TRUE(rig.gs->stats().agent_heartbeat);
  const std::uint32_t before = rig.gs->stats().agent_heartbeat->config_version;
  protocol::SetGainsCmd g;
  g.axis = protocol::Axis::kRoll;
  g.kp = 1.2;
  g.ki = 0.4;
  g.kd = 0.6;
  ASSERT_EQ(command(rig, g, 300, false)->status, AckStatus::kAccepted);
  ticks(rig, 70);  // the next heartbeat
  EXPECT_EQ(rig.gs->stats().agent_heartbeat->config_version, before + 1);
  EXPECT_NEAR(rig.rt->agent().flight().controller().pid(Axis::kRoll).gains().kp, 1.2, 1e-6);
}

}  // namespace
}  // namespace pingpose::agent
