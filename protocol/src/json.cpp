#include "pingpose/protocol/json.hpp"

#include "pingpose/common/json.hpp"

namespace pingpose::protocol {

namespace {

// pingpose-ctl's JSON of a field list: keys as Field::key, vectors and matrices as arrays,
// indexed fields as objects keyed by the index names, absent optionals as null.
class CtlJson : public JsonNodes<CtlJson> {
 public:
  explicit CtlJson(JsonWriter& w) : w_(w) {}
  JsonWriter& json() { return w_; }
  void nodeKey(const Field& f) { w_.key(f.key); }
  void time(const Field& f, std::uint64_t t) {
    w_.key(f.key).value(static_cast<unsigned long long>(t));
  }
  template <class E>
  void enumeration(const Field& f, E e, int) {
    w_.key(f.key).value(toString(e));
  }
  void flag(const Field& f, bool b) { w_.key(f.key).value(b); }
  void number(const Field& f, double v) { w_.key(f.key).value(v); }
  template <class T>
  void integer(const Field& f, T v) {
    w_.key(f.key).value(static_cast<unsigned long long>(v));
  }
  void text(const Field& f, const std::string& v) { w_.key(f.key).value(v); }
  void padding(std::size_t) {}
  template <std::size_t N>
  void vector(const Field& f, const std::array<double, N>& a, const Names<N>&) {
    w_.key(f.key).numberArray(a.begin(), a.end());
  }
  template <std::size_t R, std::size_t C>
  void matrix(const Field& f, const std::array<std::array<double, C>, R>& m, const Names<R>&,
              const Names<C>&) {
    w_.key(f.key).beginArray();
    for (const auto& row : m) w_.numberArray(row.begin(), row.end());
    w_.endArray();
  }

 private:
  JsonWriter& w_;
};

}  // namespace

std::string stateToJson(const StateMessage& s) {
  JsonWriter w;
  w.beginObject();
  w.key("type").value("state");
  CtlJson v(w);
  visitFields(v, s);
  w.endObject();
  return w.str();
}

std::string ackToJson(const Ack& a) {
  JsonWriter w;
  w.beginObject();
  w.key("type").value("ack");
  CtlJson v(w);
  visitFields(v, a);
  w.endObject();
  return w.str();
}

std::string autopilotToJson(const AutopilotStatus& a) {
  JsonWriter w;
  w.beginObject();
  w.key("type").value("autopilot");
  CtlJson v(w);
  visitFields(v, a);
  w.endObject();
  return w.str();
}

std::string autopilotFieldsToJson(const AutopilotStatus& a) {
  JsonWriter w;
  w.beginObject();
  CtlJson v(w);
  visitFields(v, a);
  w.endObject();
  return w.str();
}

}  // namespace pingpose::protocol
