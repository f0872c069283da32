#include "pingpose/session/records.hpp"

#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <cstring>

#include "pingpose/protocol/bytes.hpp"

namespace pingpose::session {

using protocol::ByteReader;
using protocol::ByteWriter;

std::string SourceAddress::toString() const {
  char buf[64];
  if (family == 6) {
    std::string s = "[";
    for (int i = 0; i < 16; i += 2) {
      std::snprintf(buf, sizeof buf, "%s%x", i ? ":" : "", (ip[i] << 8) | ip[i + 1]);
      s += buf;
    }
    return s + "]:" + std::to_string(port);
  }
  std::snprintf(buf, sizeof buf, "%u.%u.%u.%u:%u", ip[0], ip[1], ip[2], ip[3], port);
  return buf;
}

SourceAddress SourceAddress::ipv4(std::array<std::uint8_t, 4> ip4, std::uint16_t port) {
  SourceAddress a;
  a.family = 4;
  std::memcpy(a.ip.data(), ip4.data(), 4);
  a.port = port;
  return a;
}

std::string metadataToYaml(const Metadata& metadata) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  for (const auto& [key, value] : metadata) {
    out << YAML::Key << key << YAML::Value;
    // Multi-line text (config and calibration files) stays readable as a literal block.
    if (value.find('\n') != std::string::npos)
      out << YAML::Literal << value;
    else
      out << YAML::DoubleQuoted << value;
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::optional<Metadata> metadataFromYaml(std::string_view yaml) {
  try {
    const YAML::Node root = YAML::Load(std::string(yaml));
    if (!root.IsMap()) return std::nullopt;
    Metadata m;
    for (const auto& kv : root) {
      if (!kv.first.IsScalar() || !kv.second.IsScalar()) return std::nullopt;
      m[kv.first.Scalar()] = kv.second.Scalar();
    }
    return m;
  } catch (const YAML::Exception&) {
    return std::nullopt;
  }
}

void encodeGainChange(const GainChange& c, std::span<std::uint8_t, kGainChangeBytes> out) {
  ByteWriter w(out);
  w.u32(c.command_id);
  w.u8(static_cast<std::uint8_t>(c.gains.axis));
  w.u8(c.gains.limits_given ? 1 : 0);
  w.f64(c.gains.kp);
  w.f64(c.gains.ki);
  w.f64(c.gains.kd);
  w.f64(c.gains.output_min);
  w.f64(c.gains.output_max);
  w.f64(c.gains.integral_limit);
}

std::optional<GainChange> decodeGainChange(std::span<const std::uint8_t> bytes) {
  if (bytes.size() != kGainChangeBytes) return std::nullopt;
  ByteReader r(bytes);
  GainChange c;
  c.command_id = r.u32();
  const std::uint8_t axis = r.u8();
  if (axis >= protocol::kAxisCount) return std::nullopt;
  c.gains.axis = static_cast<protocol::Axis>(axis);
  c.gains.limits_given = r.u8() != 0;
  c.gains.kp = r.f64();
  c.gains.ki = r.f64();
  c.gains.kd = r.f64();
  c.gains.output_min = r.f64();
  c.gains.output_max = r.f64();
  c.gains.integral_limit = r.f64();
  return c;
}

}  // namespace pingpose::session
