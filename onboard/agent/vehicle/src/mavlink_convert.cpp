#include "pingpose/agent/mavlink_convert.hpp"

#include <algorithm>
#include <chrono>

namespace pingpose::agent {

Eigen::Quaterniond quatFromMavlink(const std::array<float, 4>& q) {
  const Eigen::Quaterniond r(q[0], q[1], q[2], q[3]);
  return r.norm() > 0.5 ? r.normalized() : Eigen::Quaterniond::Identity();
}

std::array<float, 4> quatToMavlink(const Eigen::Quaterniond& q) {
  return {static_cast<float>(q.w()), static_cast<float>(q.x()), static_cast<float>(q.y()),
          static_cast<float>(q.z())};
}

std::string statusText(const mavlink::Statustext& s) {
  const auto end = std::find(s.text.begin(), s.text.end(), '\0');
  return std::string(s.text.begin(), end);
}

mavlink::Statustext makeStatustext(std::uint8_t severity, const std::string& text) {
  mavlink::Statustext s;
  s.severity = severity;
  s.text.fill('\0');
  std::copy_n(text.begin(), std::min(text.size(), s.text.size()), s.text.begin());
  return s;
}

std::uint64_t unixTimeUs() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(
                                        std::chrono::system_clock::now().time_since_epoch())
                                        .count());
}

}  // namespace pingpose::agent
