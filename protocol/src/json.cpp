#include "pingpose/protocol/json.hpp"

#include "pingpose/common/json.hpp"

namespace pingpose::protocol {

namespace {

// pingpose-ctl's JSON of a field list: keys as Field::key, vectors and matrices as arrays,
// indexed fields as objects keyed by the index names, absent optionals as null.
class CtlJson {
 public:
  explicit CtlJson(JsonWriter& w) : w_(w) {}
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
  template <class Fn>
  void group(const Field& f, Fn&& fn) {
    w_.key(f.key).beginObject();
    fn(*this);
    w_.endObject();
  }
  template <class T>
  void object(const Field& f, const T& member) {
    group(f, [&](CtlJson& v) { visitFields(v, member); });
  }
  template <class T, std::size_t N, class Fn>
  void indexed(const Field& f, const std::array<T, N>& a, const Names<N>& names, const Names<N>&,
               Fn&& fn) {
    w_.key(f.key).beginObject();
    for (std::size_t i = 0; i < N; ++i) {
      w_.key(names[i]).beginObject();
      fn(*this, a[i]);
      w_.endObject();
    }
    w_.endObject();
  }
  template <class T, class Fn>
  void optional(const Field& f, const std::optional<T>& o, Fn&& fn) {
    w_.key(f.key);
    if (!o) {
      w_.null();
      return;
    }
    w_.beginObject();
    fn(*this, *o);
    w_.endObject();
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

}  // namespace pingpose::protocol
