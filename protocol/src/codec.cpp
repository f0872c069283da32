#include "pingpose/protocol/codec.hpp"

#include "pingpose/protocol/bytes.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>

namespace pingpose::protocol {
namespace {

// The codec's little-endian I/O with the half-float fields of PROTOCOL.md.
class Writer : public ByteWriter {
 public:
  using ByteWriter::ByteWriter;
  void f16(double v) { u16(floatToHalf(static_cast<float>(v))); }
};
class Reader : public ByteReader {
 public:
  using ByteReader::ByteReader;
  double f16() { return static_cast<double>(halfToFloat(u16())); }
};

constexpr std::int16_t kInvalidI16 = std::numeric_limits<std::int16_t>::min();

// Fixed-point with saturation; NaN travels as the reserved value -32768.
std::int16_t quantise(double v, double scale) {
  if (std::isnan(v)) return kInvalidI16;
  const double q = std::round(v * scale);
  return static_cast<std::int16_t>(std::clamp(q, -32767.0, 32767.0));
}
double dequantise(std::int16_t q, double scale) {
  if (q == kInvalidI16) return std::numeric_limits<double>::quiet_NaN();
  return static_cast<double>(q) / scale;
}
std::uint16_t quantiseU16(double v, double scale) {
  if (!(v >= 0)) return 0;  // NaN and negatives
  return static_cast<std::uint16_t>(std::min(std::round(v * scale), 65535.0));
}

void writeText(Writer& w, const std::string& text, std::size_t max_bytes) {
  std::size_t n = std::min({text.size(), max_bytes, w.remaining()});
  // Do not cut a UTF-8 sequence in half.
  if (n < text.size()) {
    while (n > 0 && (static_cast<unsigned char>(text[n]) & 0xC0) == 0x80) --n;
  }
  w.bytes({reinterpret_cast<const std::uint8_t*>(text.data()), n});
}
std::string readText(Reader& r) {
  auto b = r.rest();
  return std::string(reinterpret_cast<const char*>(b.data()), b.size());
}

constexpr std::size_t kHeartbeatBytes = 20;
constexpr std::size_t kLegacyHeartbeatBytes = 8;

// Encodes a message in the order of its field list (messages.hpp, "Field lists").
class FieldEncoder : public LeafWalk<FieldEncoder> {
 public:
  explicit FieldEncoder(Writer& w) : w_(w) {}
  void time(const Field&, std::uint64_t t) { w_.u48(t); }
  template <class E>
  void enumeration(const Field& f, E e, int) {
    if (f.wire.kind == Wire::kU8)
      w_.u8(static_cast<std::uint8_t>(e));
    else
      setBits(f, static_cast<unsigned>(e));
  }
  void flag(const Field& f, bool b) { setBits(f, b ? 1u : 0u); }
  template <class T>
  void integer(const Field&, T v) {
    static_assert(std::is_unsigned_v<T> && sizeof(T) != 3 && sizeof(T) <= 8);
    if constexpr (sizeof(T) == 1)
      w_.u8(v);
    else if constexpr (sizeof(T) == 2)
      w_.u16(v);
    else if constexpr (sizeof(T) == 4)
      w_.u32(v);
    else
      w_.u64(v);
  }
  void text(const Field& f, const std::string& s) {
    if (f.wire.kind == Wire::kShortText) {
      // The count goes in front; the text is cut to what fits after it.
      const std::size_t at = w_.size();
      w_.u8(0);
      const std::size_t before = w_.size();
      writeText(w_, s, std::min<std::size_t>(f.wire.limit, 255));
      w_.patchU8(at, static_cast<std::uint8_t>(w_.size() - before));
      return;
    }
    writeText(w_, s, f.wire.limit ? f.wire.limit : w_.remaining());
  }
  void padding(std::size_t bytes) {
    for (std::size_t i = 0; i < bytes; ++i) w_.u8(0);
  }
  template <class T>
  void count(const Field&, const std::vector<T>& a) {
    w_.u8(static_cast<std::uint8_t>(std::min<std::size_t>(a.size(), 255)));
  }
  template <class Fn>
  void counters(const Field&, const std::vector<std::uint32_t>& a, std::size_t, Fn&&) {
    // Bound and data read once: the byte stores below may alias anything.
    const std::uint32_t* p = a.data();
    const std::size_t n = std::min<std::size_t>(a.size(), 255);
    for (std::size_t i = 0; i < n; ++i) w_.u32(p[i]);
  }
  void number(const Field& f, double v) {
    switch (f.wire.kind) {
      case Wire::kUnitU8: {
        const double c = std::isfinite(v) ? std::clamp(v, 0.0, 1.0) : 0.0;
        w_.u8(static_cast<std::uint8_t>(std::round(c * 255.0)));
        break;
      }
      case Wire::kFixedI16:
        w_.i16(quantise(v, f.wire.scale));
        break;
      case Wire::kFixedU16:
        w_.u16(quantiseU16(v, f.wire.scale));
        break;
      case Wire::kHalf:
        w_.f16(v);
        break;
      default:
        w_.u8(0);  // unreachable for the lists in messages.hpp (test_fields checks)
    }
  }
  template <class T, class Fn>
  void optional(const Field& f, const std::optional<T>& o, Fn&& fn) {
    setBits(f, o ? 1u : 0u);
    if (o) fn(*this, *o);
  }

 private:
  // The flags byte is written where the first flag field is visited and completed by the
  // later ones.
  void setBits(const Field& f, unsigned value) {
    if (!flags_at_) {
      flags_at_ = w_.size();
      w_.u8(0);
    }
    const unsigned mask = (1u << f.wire.bits) - 1u;
    flags_ = static_cast<std::uint8_t>(flags_ | ((value & mask) << f.wire.bit));
    w_.patchU8(*flags_at_, flags_);
  }
  Writer& w_;
  std::optional<std::size_t> flags_at_;
  std::uint8_t flags_ = 0;
};

// Decodes what FieldEncoder wrote; ok() is false for an enum value out of range (the reader
// records a short read itself).
class FieldDecoder : public LeafWalk<FieldDecoder> {
 public:
  explicit FieldDecoder(Reader& r) : r_(r) {}
  bool ok() const { return ok_ && r_.ok(); }
  void time(const Field&, std::uint64_t& t) { t = r_.u48(); }
  template <class E>
  void enumeration(const Field& f, E& e, int count) {
    const unsigned v = f.wire.kind == Wire::kU8 ? r_.u8() : bits(f);
    if (v < f.wire.first || v >= static_cast<unsigned>(count)) ok_ = false;
    e = static_cast<E>(v);
  }
  void flag(const Field& f, bool& b) { b = bits(f) != 0; }
  template <class T>
  void integer(const Field&, T& v) {
    if constexpr (sizeof(T) == 1)
      v = r_.u8();
    else if constexpr (sizeof(T) == 2)
      v = r_.u16();
    else if constexpr (sizeof(T) == 4)
      v = r_.u32();
    else
      v = r_.u64();
  }
  void text(const Field& f, std::string& s) {
    if (f.wire.kind == Wire::kShortText) {
      const std::size_t n = r_.u8();
      if (n > f.wire.limit || n > r_.remaining()) {
        ok_ = false;
        return;
      }
      const auto b = r_.bytes(n);
      s.assign(reinterpret_cast<const char*>(b.data()), b.size());
      return;
    }
    if (f.wire.limit && r_.remaining() > f.wire.limit) {
      ok_ = false;
      return;
    }
    s = readText(r_);
  }
  void padding(std::size_t bytes) {
    for (std::size_t i = 0; i < bytes; ++i) r_.u8();
  }
  template <class T>
  void count(const Field&, std::vector<T>&) {
    count_ = r_.u8();
  }
  // The counters fill the rest of the payload: a short or long one is malformed (ok(), and
  // decodeFields' check that nothing is left).
  template <class Fn>
  void counters(const Field&, std::vector<std::uint32_t>& a, std::size_t, Fn&&) {
    if (!r_.ok() || r_.remaining() != 4u * count_) {
      ok_ = false;
      return;
    }
    a.resize(count_);
    for (auto& x : a) x = r_.u32();
  }
  void number(const Field& f, double& v) {
    switch (f.wire.kind) {
      case Wire::kUnitU8:
        v = r_.u8() / 255.0;
        break;
      case Wire::kFixedI16:
        v = dequantise(r_.i16(), f.wire.scale);
        break;
      case Wire::kFixedU16:
        v = r_.u16() / f.wire.scale;
        break;
      case Wire::kHalf:
        v = r_.f16();
        break;
      default:
        ok_ = false;
    }
  }
  template <class T, class Fn>
  void optional(const Field& f, std::optional<T>& o, Fn&& fn) {
    if (bits(f)) {
      T t{};
      fn(*this, t);
      o = t;
    } else {
      o.reset();
    }
  }

 private:
  unsigned bits(const Field& f) {
    if (!flags_) flags_ = r_.u8();
    return (*flags_ >> f.wire.bit) & ((1u << f.wire.bits) - 1u);
  }
  Reader& r_;
  std::optional<std::uint8_t> flags_;
  std::size_t count_ = 0;
  bool ok_ = true;
};

// flatten: the field list inlines into straight-line code (each Field's wire encoding is a
// constant then); noinline: one function per message, so the callers that switch on the
// message kind stay small.
template <class M>
[[gnu::flatten, gnu::noinline]] void encodeFields(Writer& w, const M& m) {
  FieldEncoder e(w);
  visitFields(e, m);
}

// The payload's length follows from its fields (a state's truth bit, a text's end, the
// counters' count); any other length is malformed.
template <class M>
[[gnu::flatten, gnu::noinline]] bool decodeFields(Reader& r, M& m) {
  FieldDecoder d(r);
  visitFields(d, m);
  return d.ok() && r.remaining() == 0;
}

static_assert(kMaxAckReasonBytes == 255, "Ack's field list: reason's Wire::limit");

void encodeCommand(Writer& w, const Command& c) {
  w.u32(c.id);
  w.u8(static_cast<std::uint8_t>(c.kind()));
  std::visit(
      [&](const auto& b) {
        using T = std::decay_t<decltype(b)>;
        if constexpr (std::is_same_v<T, TakeOffCmd>) {
          w.f32(b.height_m);
        } else if constexpr (std::is_same_v<T, SetSetpointCmd>) {
          w.f32(b.x_m);
          w.f32(b.y_m);
          w.f32(b.z_m);
          w.f32(b.yaw_rad);
        } else if constexpr (std::is_same_v<T, SetGainsCmd>) {
          w.u8(static_cast<std::uint8_t>(b.axis));
          w.u8(b.limits_given ? 1 : 0);
          w.f32(b.kp);
          w.f32(b.ki);
          w.f32(b.kd);
          w.f32(b.output_min);
          w.f32(b.output_max);
          w.f32(b.integral_limit);
        } else if constexpr (std::is_same_v<T, SetThumbnailsCmd>) {
          w.f32(b.rate_hz);
          w.u16(b.width_px);
          w.u16(b.height_px);
        } else if constexpr (std::is_same_v<T, GetSchemaCmd>) {
          w.u16(b.page);
        } else if constexpr (std::is_same_v<T, SetColourThresholdsCmd>) {
          w.f32(b.hue_min_deg);
          w.f32(b.hue_max_deg);
          w.f32(b.min_saturation);
          w.f32(b.min_value);
        } else if constexpr (std::is_same_v<T, SimulatorCmd>) {
          // Three numbers whose meaning the action gives (PROTOCOL.md 5.7).
          w.u8(static_cast<std::uint8_t>(b.action));
          const bool gust = b.action == SimAction::kGust;
          w.f32(gust ? b.speed_m_s : b.x_m);
          w.f32(gust ? b.direction_rad : b.y_m);
          w.f32(gust ? b.duration_s : b.yaw_rad);
        }
      },
      c.body);
}

// Parses a command's arguments; empty on success, else why, naming the argument.
std::optional<std::string> decodeCommandBody(Reader& r, std::uint8_t kind, Command& c) {
  const std::size_t n = r.remaining();
  const auto kindName = [&] { return std::string(toString(static_cast<CommandKind>(kind))); };
  auto length = [&](std::size_t want) -> std::optional<std::string> {
    if (n == want) return std::nullopt;
    return kindName() + ": arguments are " + std::to_string(n) + " bytes, expected " +
           std::to_string(want);
  };
  switch (static_cast<CommandKind>(kind)) {
    case CommandKind::kArm:
      c.body = ArmCmd{};
      return length(0);
    case CommandKind::kDisarm:
      c.body = DisarmCmd{};
      return length(0);
    case CommandKind::kLand:
      c.body = LandCmd{};
      return length(0);
    case CommandKind::kHold:
      c.body = HoldCmd{};
      return length(0);
    case CommandKind::kGetConfig:
      c.body = GetConfigCmd{};
      return length(0);
    case CommandKind::kEmergencyStop:
      c.body = EmergencyStopCmd{};
      return length(0);
    case CommandKind::kReset:
      c.body = ResetCmd{};
      return length(0);
    case CommandKind::kGetSchema: {
      if (auto e = length(2)) return e;
      c.body = GetSchemaCmd{r.u16()};
      return std::nullopt;
    }
    case CommandKind::kTakeOff: {
      if (auto e = length(4)) return e;
      c.body = TakeOffCmd{r.f32()};
      return std::nullopt;
    }
    case CommandKind::kSetSetpoint: {
      if (auto e = length(16)) return e;
      SetSetpointCmd s;
      s.x_m = r.f32();
      s.y_m = r.f32();
      s.z_m = r.f32();
      s.yaw_rad = r.f32();
      c.body = s;
      return std::nullopt;
    }
    case CommandKind::kSetGains: {
      if (auto e = length(26)) return e;
      SetGainsCmd g;
      const std::uint8_t axis = r.u8();
      const std::uint8_t flags = r.u8();
      if (axis >= kAxisCount)
        return "set_gains: axis = " + std::to_string(axis) + " outside [0, " +
               std::to_string(kAxisCount - 1) + "]";
      if (flags > 1) {
        char buf[96];
        std::snprintf(buf, sizeof buf,
                      "set_gains: flags = 0x%02x: only bit 0 (limits given) is defined", flags);
        return std::string(buf);
      }
      g.axis = static_cast<Axis>(axis);
      g.limits_given = flags & 1;
      g.kp = r.f32();
      g.ki = r.f32();
      g.kd = r.f32();
      g.output_min = r.f32();
      g.output_max = r.f32();
      g.integral_limit = r.f32();
      c.body = g;
      return std::nullopt;
    }
    case CommandKind::kSetThumbnails: {
      if (auto e = length(8)) return e;
      SetThumbnailsCmd t;
      t.rate_hz = r.f32();
      t.width_px = r.u16();
      t.height_px = r.u16();
      c.body = t;
      return std::nullopt;
    }
    case CommandKind::kSimulator: {
      if (auto e = length(13)) return e;
      SimulatorCmd m;
      const std::uint8_t action = r.u8();
      if (action < 1 || action > kMaxSimAction)
        return "simulator: action = " + std::to_string(action) + " outside [1, " +
               std::to_string(kMaxSimAction) + "]";
      m.action = static_cast<SimAction>(action);
      const double a = r.f32(), b = r.f32(), c3 = r.f32();
      if (m.action == SimAction::kGust) {
        m.speed_m_s = a;
        m.direction_rad = b;
        m.duration_s = c3;
      } else {
        m.x_m = a;
        m.y_m = b;
        m.yaw_rad = c3;
      }
      c.body = m;
      return std::nullopt;
    }
    case CommandKind::kSetColourThresholds: {
      if (auto e = length(16)) return e;
      SetColourThresholdsCmd t;
      t.hue_min_deg = r.f32();
      t.hue_max_deg = r.f32();
      t.min_saturation = r.f32();
      t.min_value = r.f32();
      c.body = t;
      return std::nullopt;
    }
  }
  return "unknown command kind " + std::to_string(kind) + " (known: 1.." +
         std::to_string(kMaxCommandKind) + ")";
}

}  // namespace

const char* toString(DropReason reason) {
  switch (reason) {
    case DropReason::kNone:
      return "none";
    case DropReason::kTooShort:
      return "too_short";
    case DropReason::kTooLong:
      return "too_long";
    case DropReason::kBadMagic:
      return "bad_magic";
    case DropReason::kBadVersion:
      return "bad_version";
    case DropReason::kBadTag:
      return "bad_tag";
    case DropReason::kReplayed:
      return "replayed";
    case DropReason::kMalformed:
      return "malformed";
    case DropReason::kUnknownType:
      return "unknown_type";
    case DropReason::kUnexpected:
      return "unexpected";
    case DropReason::kFutureStamp:
      return "future_stamp";
    case DropReason::kUnbound:
      return "unbound";
  }
  return "?";
}

std::size_t encodeUnsigned(const Header& header, const Message& message,
                           std::span<std::uint8_t> out) {
  Writer w(out.subspan(0, std::min(out.size(), kMaxDatagramBytes - kTagBytes)));
  w.u8(kMagic);
  w.u8(header.version);
  w.u8(static_cast<std::uint8_t>(messageType(message)));
  w.u8(header.flags);
  w.u16(header.sender_id);
  w.u16(header.sequence);
  w.u48(header.stamp_10us & 0xFFFFFFFFFFFFull);
  std::visit(
      [&](const auto& m) {
        using T = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<T, Heartbeat>) {
          if (header.version == kLegacyProtocolVersion) {
            // Version 1 is the version 2 layout cut after uptime_ms.
            std::array<std::uint8_t, kHeartbeatBytes> full{};
            Writer fw(full);
            encodeFields(fw, m);
            w.bytes(std::span(full).first(kLegacyHeartbeatBytes));
          } else {
            encodeFields(w, m);
          }
        } else if constexpr (std::is_same_v<T, StateMessage> || std::is_same_v<T, Event> ||
                             std::is_same_v<T, Ack> || std::is_same_v<T, LinkStats> ||
                             std::is_same_v<T, AutopilotStatus>) {
          encodeFields(w, m);
        } else if constexpr (std::is_same_v<T, Fragment>) {
          w.u8(static_cast<std::uint8_t>(m.content));
          w.u8(0);
          w.u16(m.transfer_id);
          w.u16(m.index);
          w.u16(m.count);
          w.u32(m.offset);
          w.u32(m.total_size);
          w.bytes(m.data);
        } else if constexpr (std::is_same_v<T, Command>) {
          encodeCommand(w, m);
        } else if constexpr (std::is_same_v<T, Notice>) {
          w.u8(m.reason);
          w.u8(m.dropped_type);
          w.u16(0);
          w.u64(m.session_id);
        }
      },
      message);
  return w.ok() ? w.size() : 0;
}

std::optional<Header> decodeHeader(std::span<const std::uint8_t> bytes, DropReason* why,
                                   bool accept_legacy) {
  auto fail = [&](DropReason r) -> std::optional<Header> {
    if (why) *why = r;
    return std::nullopt;
  };
  if (bytes.size() < kHeaderBytes) return fail(DropReason::kTooShort);
  Reader r(bytes);
  if (r.u8() != kMagic) return fail(DropReason::kBadMagic);
  Header h;
  h.version = r.u8();
  if (h.version != kProtocolVersion && !(accept_legacy && h.version == kLegacyProtocolVersion))
    return fail(DropReason::kBadVersion);
  h.type = static_cast<MessageType>(r.u8());
  h.flags = r.u8();
  h.sender_id = r.u16();
  h.sequence = r.u16();
  h.stamp_10us = r.u48();
  if (why) *why = DropReason::kNone;
  return h;
}

std::optional<Datagram> decodeUnsigned(std::span<const std::uint8_t> bytes, DropReason* why,
                                       std::string* error, bool accept_legacy) {
  DropReason reason = DropReason::kNone;
  auto fail = [&](DropReason r) -> std::optional<Datagram> {
    if (why) *why = r;
    return std::nullopt;
  };
  if (bytes.size() > kMaxDatagramBytes - kTagBytes) return fail(DropReason::kTooLong);
  auto header = decodeHeader(bytes, &reason, accept_legacy);
  if (!header) return fail(reason);
  const bool legacy = header->version == kLegacyProtocolVersion;
  Reader r(bytes.subspan(kHeaderBytes));
  Datagram d{*header, Heartbeat{}};
  bool ok = false;
  switch (header->type) {
    case MessageType::kHeartbeat: {
      if (r.remaining() != (legacy ? kLegacyHeartbeatBytes : kHeartbeatBytes))
        return fail(DropReason::kMalformed);
      Heartbeat hb;
      if (legacy) {
        // Version 1 is the version 2 layout cut after uptime_ms (session and configuration
        // version 0).
        std::array<std::uint8_t, kHeartbeatBytes> full{};
        const auto payload = r.rest();
        std::copy(payload.begin(), payload.end(), full.begin());
        Reader fr(full);
        ok = decodeFields(fr, hb);
      } else {
        ok = decodeFields(r, hb);
      }
      d.message = hb;
      break;
    }
    case MessageType::kState: {
      StateMessage s;
      ok = decodeFields(r, s);
      d.message = std::move(s);
      break;
    }
    case MessageType::kEvent: {
      Event e;
      ok = decodeFields(r, e);
      d.message = std::move(e);
      break;
    }
    case MessageType::kFragment: {
      Fragment f;
      const std::uint8_t content = r.u8();
      r.u8();
      f.transfer_id = r.u16();
      f.index = r.u16();
      f.count = r.u16();
      f.offset = r.u32();
      f.total_size = r.u32();
      if (!r.ok()) return fail(DropReason::kMalformed);
      if (content != static_cast<std::uint8_t>(ContentType::kThumbnail) &&
          content != static_cast<std::uint8_t>(ContentType::kConfig) &&
          content != static_cast<std::uint8_t>(ContentType::kSchema))
        return fail(DropReason::kMalformed);
      f.content = static_cast<ContentType>(content);
      auto data = r.rest();
      // Consistency of the fragment on its own; the reassembler checks it against its transfer.
      if (f.count == 0 || f.index >= f.count || f.total_size > (1u << 20) ||
          static_cast<std::uint64_t>(f.offset) + data.size() > f.total_size)
        return fail(DropReason::kMalformed);
      f.data.assign(data.begin(), data.end());
      d.message = std::move(f);
      ok = true;
      break;
    }
    case MessageType::kCommand: {
      Command c;
      c.id = r.u32();
      const std::uint8_t kind = r.u8();
      if (!r.ok()) return fail(DropReason::kMalformed);  // no id to answer
      if (auto e = decodeCommandBody(r, kind, c)) {
        if (error) *error = *e;
        return fail(DropReason::kMalformed);
      }
      d.message = std::move(c);
      ok = true;
      break;
    }
    case MessageType::kNotice: {
      if (r.remaining() != 12) return fail(DropReason::kMalformed);
      Notice n;
      n.reason = r.u8();
      n.dropped_type = r.u8();
      r.u16();
      n.session_id = r.u64();
      d.message = n;
      ok = r.ok();
      break;
    }
    case MessageType::kLinkStats: {
      LinkStats l;
      ok = decodeFields(r, l);
      d.message = std::move(l);
      break;
    }
    case MessageType::kAutopilotStatus: {
      AutopilotStatus a;
      ok = decodeFields(r, a);
      d.message = std::move(a);
      break;
    }
    case MessageType::kAck: {
      Ack a;
      ok = decodeFields(r, a);
      d.message = std::move(a);
      break;
    }
    default:
      return fail(DropReason::kUnknownType);
  }
  if (!ok) return fail(DropReason::kMalformed);
  if (why) *why = DropReason::kNone;
  return d;
}

std::uint16_t floatToHalf(float value) {
  const std::uint32_t f = std::bit_cast<std::uint32_t>(value);
  const std::uint16_t sign = static_cast<std::uint16_t>((f >> 16) & 0x8000);
  const std::uint32_t exp = (f >> 23) & 0xFF;
  std::uint32_t mant = f & 0x7FFFFF;
  if (exp == 0xFF) {  // inf or NaN (keep NaN quiet and non-zero)
    return static_cast<std::uint16_t>(sign | 0x7C00 | (mant ? 0x200 : 0));
  }
  const int e = static_cast<int>(exp) - 127 + 15;
  if (e >= 31) return static_cast<std::uint16_t>(sign | 0x7C00);  // overflow -> inf
  if (e <= 0) {
    if (e < -10) return sign;  // underflow to zero
    // Subnormal: shift the mantissa with its implicit bit into place, round to nearest even.
    mant |= 0x800000;
    const int shift = 14 - e;
    std::uint32_t half_mant = mant >> shift;
    const std::uint32_t rem = mant & ((1u << shift) - 1);
    const std::uint32_t halfway = 1u << (shift - 1);
    if (rem > halfway || (rem == halfway && (half_mant & 1))) ++half_mant;
    return static_cast<std::uint16_t>(sign | half_mant);
  }
  std::uint32_t half = (static_cast<std::uint32_t>(e) << 10) | (mant >> 13);
  const std::uint32_t rem = mant & 0x1FFF;
  // Carry into the exponent is correct: it rounds up to the next binade (or to inf).
  if (rem > 0x1000 || (rem == 0x1000 && (half & 1))) ++half;
  return static_cast<std::uint16_t>(sign | half);
}

float halfToFloat(std::uint16_t h) {
  const std::uint32_t sign = static_cast<std::uint32_t>(h & 0x8000) << 16;
  const std::uint32_t exp = (h >> 10) & 0x1F;
  std::uint32_t mant = h & 0x3FF;
  std::uint32_t f;
  if (exp == 0) {
    if (mant == 0) {
      f = sign;
    } else {  // subnormal: normalise
      int e = -1;
      do {
        ++e;
        mant <<= 1;
      } while ((mant & 0x400) == 0);
      f = sign | (static_cast<std::uint32_t>(127 - 15 - e) << 23) | ((mant & 0x3FF) << 13);
    }
  } else if (exp == 0x1F) {
    f = sign | 0x7F800000 | (mant << 13);
  } else {
    f = sign | ((exp - 15 + 127) << 23) | (mant << 13);
  }
  return std::bit_cast<float>(f);
}

std::string toHex(std::span<const std::uint8_t> bytes, bool spaced) {
  static const char* kDigits = "0123456789abcdef";
  std::string s;
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    if (spaced && i) s += ' ';
    s += kDigits[bytes[i] >> 4];
    s += kDigits[bytes[i] & 0xF];
  }
  return s;
}

std::optional<std::vector<std::uint8_t>> fromHex(std::string_view hex) {
  std::vector<std::uint8_t> out;
  int nibble = -1;
  for (char c : hex) {
    int v;
    if (c >= '0' && c <= '9')
      v = c - '0';
    else if (c >= 'a' && c <= 'f')
      v = c - 'a' + 10;
    else if (c >= 'A' && c <= 'F')
      v = c - 'A' + 10;
    else if (c == ' ' || c == '\n' || c == '\t' || c == '\r')
      continue;
    else
      return std::nullopt;
    if (nibble < 0) {
      nibble = v;
    } else {
      out.push_back(static_cast<std::uint8_t>(nibble << 4 | v));
      nibble = -1;
    }
  }
  if (nibble >= 0) return std::nullopt;
  return out;
}

}  // namespace pingpose::protocol
