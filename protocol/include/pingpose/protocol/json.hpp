#pragma once
// JSON rendering of telemetry for pingpose-ctl and scripts (keys listed in PROTOCOL.md,
// "JSON output"). SI units; flight state as its lower-case name.
#include <string>

#include "pingpose/common/json.hpp"
#include "pingpose/protocol/messages.hpp"

namespace pingpose::protocol {

std::string stateToJson(const StateMessage& state);
std::string ackToJson(const Ack& ack);
// {"type":"autopilot", then the fields of AutopilotStatus's list}.
std::string autopilotToJson(const AutopilotStatus& status);
// The fields alone, as one object (pingpose-ctl status's "autopilot" key).
std::string autopilotFieldsToJson(const AutopilotStatus& status);

// The nested kinds of a field list as JSON: a group or object field is an object of its
// members, an indexed field an object keyed by its index names, an absent optional null.
// For the JSON visitors (pingpose-ctl's, the MCAP messages'), which differ in their leaves
// and keys: Derived supplies json() (its writer) and nodeKey(field) (writes the field's key).
template <class Derived>
struct JsonNodes {
  template <class Fn>
  void group(const Field& f, Fn&& fn) {
    self().nodeKey(f);
    self().json().beginObject();
    fn(self());
    self().json().endObject();
  }
  template <class T>
  void object(const Field& f, const T& member) {
    group(f, [&](Derived& v) { visitFields(v, member); });
  }
  template <class T, std::size_t N, class Fn>
  void indexed(const Field& f, const std::array<T, N>& a, const Names<N>& names, const Names<N>&,
               Fn&& fn) {
    JsonWriter& w = self().json();
    self().nodeKey(f);
    w.beginObject();
    for (std::size_t i = 0; i < N; ++i) {
      w.plainKey(names[i]).beginObject();
      fn(self(), a[i]);
      w.endObject();
    }
    w.endObject();
  }
  template <class T, class Fn>
  void optional(const Field& f, const std::optional<T>& o, Fn&& fn) {
    self().nodeKey(f);
    if (!o) {
      self().json().null();
      return;
    }
    self().json().beginObject();
    fn(self(), *o);
    self().json().endObject();
  }

 private:
  Derived& self() { return static_cast<Derived&>(*this); }
};

}  // namespace pingpose::protocol
