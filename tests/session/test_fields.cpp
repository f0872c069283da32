// Every output of a message with a field list enumerates exactly the fields of its list
// (visitFields in messages.hpp and codec.hpp): the codec, pingpose-ctl's JSON (state), the CSV,
// the MCAP message and its JSON schema. StateMessage, Heartbeat, Event, LinkStats, Ack and
// AutopilotStatus.
// Adding a field to one of them without listing it fails MembersAreAllListed; a
// listed field is then carried by every output, which the other tests check by giving every
// leaf a distinct value and finding each value, once and in list order, in each output.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "pingpose/protocol/codec.hpp"
#include "pingpose/protocol/json.hpp"
#include "pingpose/protocol/messages.hpp"
#include "pingpose/session/export_fields.hpp"

namespace pingpose::session {
namespace {

namespace pp = pingpose::protocol;
using pp::Field;

// --- Members of an aggregate, counted by brace initialisation ---
struct AnyMember {
  template <class T>
  operator T() const;  // only in unevaluated contexts
};
template <class T, class... A>
constexpr std::size_t memberCount() {
  if constexpr (requires { T{A{}..., AnyMember{}}; })
    return memberCount<T, A..., AnyMember>();
  else
    return sizeof...(A);
}

// Counts the members a field list visits at its own level (a group only nests in JSON, so
// its members count; an object, indexed or optional field is one member).
struct MemberCounter {
  std::size_t n = 0;
  void time(const Field&, std::uint64_t) { ++n; }
  template <class E>
  void enumeration(const Field&, E, int) {
    ++n;
  }
  void flag(const Field&, bool) { ++n; }
  void number(const Field&, double) { ++n; }
  template <class T>
  void integer(const Field&, T) {
    ++n;
  }
  void text(const Field&, const std::string&) { ++n; }
  void padding(std::size_t) {}
  template <class A>
  void count(const Field&, const A&) {}  // a wire length, not a member
  template <class A, class Fn>
  void counters(const Field&, const A&, std::size_t, Fn&&) {
    ++n;
  }
  template <class A, class... Names>
  void vector(const Field&, const A&, const Names&...) {
    ++n;
  }
  template <class A, class R, class C>
  void matrix(const Field&, const A&, const R&, const C&) {
    ++n;
  }
  template <class Fn>
  void group(const Field&, Fn&& fn) {
    fn(*this);
  }
  template <class T>
  void object(const Field&, const T&) {
    ++n;
  }
  template <class A, class N, class U, class Fn>
  void indexed(const Field&, const A&, const N&, const U&, Fn&&) {
    ++n;
  }
  template <class O, class Fn>
  void optional(const Field&, const O&, Fn&&) {
    ++n;
  }
};

template <class T>
std::size_t listedMembers() {
  MemberCounter c;
  const T t{};
  pp::visitFields(c, t);
  return c.n;
}

TEST(Fields, MembersAreAllListed) {
  EXPECT_EQ(listedMembers<pp::StateMessage>(), memberCount<pp::StateMessage>());
  EXPECT_EQ(listedMembers<pp::StateMessage::Truth>(), memberCount<pp::StateMessage::Truth>());
  EXPECT_EQ(listedMembers<pp::PidTerms>(), memberCount<pp::PidTerms>());
  EXPECT_EQ(listedMembers<pp::VehicleCommandTerms>(), memberCount<pp::VehicleCommandTerms>());
  EXPECT_EQ(listedMembers<pp::StageTiming>(), memberCount<pp::StageTiming>());
  EXPECT_EQ(listedMembers<pp::Heartbeat>(), memberCount<pp::Heartbeat>());
  EXPECT_EQ(listedMembers<pp::Event>(), memberCount<pp::Event>());
  EXPECT_EQ(listedMembers<pp::LinkStats>(), memberCount<pp::LinkStats>());
  EXPECT_EQ(listedMembers<pp::Ack>(), memberCount<pp::Ack>());
  EXPECT_EQ(listedMembers<pp::AutopilotStatus>(), memberCount<pp::AutopilotStatus>());
  EXPECT_EQ(memberCount<pp::AutopilotStatus>(), 12u);
  EXPECT_EQ(memberCount<pp::Heartbeat>(), 6u);
  EXPECT_EQ(memberCount<pp::LinkStats>(), 6u);
  // The counter itself: 15 members of StateMessage today (setpoint is two).
  EXPECT_EQ(memberCount<pp::StateMessage>(), 15u);
}

// --- One value per leaf ---
struct Leaf {
  enum Kind { kTime, kText, kNumber } kind;
  double number = 0;  // time in microseconds; flags 0/1
  std::string text;   // enumerations
};

// Gives every leaf a distinct value that its wire encoding carries exactly. Filler and
// Collector walk the lists themselves (not through LeafWalk, which the codec uses), so a
// fault there shows in the round trip.
struct Filler {
  int k = 0;
  void time(const Field&, std::uint64_t& t) { t = 1000003ull * static_cast<std::uint64_t>(++k); }
  template <class E>
  void enumeration(const Field&, E& e, int count) {
    ++k;
    e = static_cast<E>(count - 1);  // the last value: catches a too-narrow bit field
  }
  void flag(const Field&, bool& b) {
    ++k;
    b = true;
  }
  template <class T>
  void integer(const Field&, T& v) {
    v = static_cast<T>(100 + ++k);
  }
  void text(const Field&, std::string& t) { t = "text" + std::to_string(++k); }
  void padding(std::size_t) {}
  template <class A>
  void count(const Field&, A&) {}
  template <class Fn>
  void counters(const Field&, std::vector<std::uint32_t>& a, std::size_t n, Fn&&) {
    a.resize(n);
    for (auto& x : a) x = static_cast<std::uint32_t>(1000 + ++k);
  }
  void number(const Field& f, double& v) {
    ++k;
    switch (f.wire.kind) {
      case pp::Wire::kUnitU8:
        v = k / 255.0;
        break;
      case pp::Wire::kHalf:
        v = k;  // integers up to 2048 are exact halves
        break;
      default:
        v = (k % 2 ? k : -k) / f.wire.scale;
        if (f.wire.kind == pp::Wire::kFixedU16) v = std::abs(v);
    }
  }
  template <std::size_t N>
  void vector(const Field& f, std::array<double, N>& a, const pp::Names<N>&) {
    for (double& x : a) number(f, x);
  }
  template <std::size_t R, std::size_t C>
  void matrix(const Field& f, std::array<std::array<double, C>, R>& m, const pp::Names<R>&,
              const pp::Names<C>&) {
    for (auto& row : m)
      for (double& x : row) number(f, x);
  }
  template <class Fn>
  void group(const Field&, Fn&& fn) {
    fn(*this);
  }
  template <class T>
  void object(const Field&, T& member) {
    pp::visitFields(*this, member);
  }
  template <class T, std::size_t N, class Fn>
  void indexed(const Field&, std::array<T, N>& a, const pp::Names<N>&, const pp::Names<N>&,
               Fn&& fn) {
    for (auto& e : a) fn(*this, e);
  }
  template <class T, class Fn>
  void optional(const Field&, std::optional<T>& o, Fn&& fn) {
    o.emplace();
    fn(*this, *o);
  }
};

// The leaves in list order; an absent optional is one null leaf (kText "null").
struct Collector {
  std::vector<Leaf> leaves;
  void time(const Field&, std::uint64_t t) {
    leaves.push_back({Leaf::kTime, static_cast<double>(t), {}});
  }
  template <class E>
  void enumeration(const Field&, E e, int) {
    leaves.push_back({Leaf::kText, 0, pp::toString(e)});
  }
  void flag(const Field&, bool b) { leaves.push_back({Leaf::kNumber, b ? 1.0 : 0.0, {}}); }
  void number(const Field&, double v) { leaves.push_back({Leaf::kNumber, v, {}}); }
  template <class T>
  void integer(const Field& f, T v) {
    const double x = static_cast<double>(v);
    number(f, f.export_scale != 0 ? x * f.export_scale : x);
  }
  void text(const Field&, const std::string& t) { leaves.push_back({Leaf::kText, 0, t}); }
  void padding(std::size_t) {}
  template <class A>
  void count(const Field&, const A&) {}
  template <class Fn>
  void counters(const Field& f, const std::vector<std::uint32_t>& a, std::size_t n, Fn&&) {
    for (std::size_t i = 0; i < n; ++i) number(f, i < a.size() ? a[i] : 0);
  }
  template <std::size_t N>
  void vector(const Field& f, const std::array<double, N>& a, const pp::Names<N>&) {
    for (double x : a) number(f, x);
  }
  template <std::size_t R, std::size_t C>
  void matrix(const Field& f, const std::array<std::array<double, C>, R>& m, const pp::Names<R>&,
              const pp::Names<C>&) {
    for (const auto& row : m)
      for (double x : row) number(f, x);
  }
  template <class Fn>
  void group(const Field&, Fn&& fn) {
    fn(*this);
  }
  template <class T>
  void object(const Field&, const T& member) {
    pp::visitFields(*this, member);
  }
  template <class T, std::size_t N, class Fn>
  void indexed(const Field&, const std::array<T, N>& a, const pp::Names<N>&, const pp::Names<N>&,
               Fn&& fn) {
    for (const auto& e : a) fn(*this, e);
  }
  template <class T, class Fn>
  void optional(const Field&, const std::optional<T>& o, Fn&& fn) {
    if (o)
      fn(*this, *o);
    else
      leaves.push_back({Leaf::kText, 0, "null"});
  }
};

template <class M>
std::vector<Leaf> leavesOf(const M& m) {
  Collector c;
  pp::visitFields(c, m);
  return c.leaves;
}

template <class M>
M filledMessage() {
  M m{};
  Filler f;
  pp::visitFields(f, m);
  return m;
}

pp::StateMessage filled(bool truth) {
  pp::StateMessage s;
  Filler f;
  pp::visitFields(f, s);
  if (!truth) s.truth.reset();
  return s;
}

// --- A small JSON reader: the scalars of a document as (path, text) in document order ---
struct Scalar {
  std::string path;
  std::string text;  // strings without quotes (no escapes in these documents), else raw
  bool is_string = false;
};

class JsonFlattener {
 public:
  explicit JsonFlattener(const std::string& s) : s_(s) {}
  std::optional<std::vector<Scalar>> run() {
    if (!value("") || i_ != s_.size()) return std::nullopt;
    return out_;
  }

 private:
  bool value(const std::string& path) {
    if (i_ >= s_.size()) return false;
    const char c = s_[i_];
    if (c == '{') {
      ++i_;
      if (s_[i_] == '}') return ++i_, true;
      while (true) {
        std::string key;
        if (!string(key) || s_[i_++] != ':') return false;
        if (!value(path.empty() ? key : path + "." + key)) return false;
        if (s_[i_] == ',') {
          ++i_;
          continue;
        }
        return s_[i_++] == '}';
      }
    }
    if (c == '[') {
      ++i_;
      if (s_[i_] == ']') return ++i_, true;
      for (int n = 0;; ++n) {
        if (!value(path + "[" + std::to_string(n) + "]")) return false;
        if (s_[i_] == ',') {
          ++i_;
          continue;
        }
        return s_[i_++] == ']';
      }
    }
    if (c == '"') {
      std::string text;
      if (!string(text)) return false;
      out_.push_back({path, text, true});
      return true;
    }
    const std::size_t start = i_;
    while (i_ < s_.size() && std::string_view(",}]").find(s_[i_]) == std::string_view::npos) ++i_;
    out_.push_back({path, s_.substr(start, i_ - start), false});
    return i_ > start;
  }
  bool string(std::string& text) {
    if (s_[i_] != '"') return false;
    const std::size_t end = s_.find('"', i_ + 1);
    if (end == std::string::npos) return false;
    text = s_.substr(i_ + 1, end - i_ - 1);
    i_ = end + 1;
    return true;
  }
  const std::string& s_;
  std::size_t i_ = 0;
  std::vector<Scalar> out_;
};

std::vector<Scalar> flatten(const std::string& json) {
  auto r = JsonFlattener(json).run();
  EXPECT_TRUE(r.has_value()) << json;
  return r.value_or(std::vector<Scalar>{});
}

double parse(const std::string& text) {
  double v = std::nan("");
  std::from_chars(text.data(), text.data() + text.size(), v);
  return v;
}

// Each output cell matches its leaf: text for enumerations and null, numbers within rel_tol
// (0 for the exports' shortest round-trip numbers), times scaled to the output's unit.
void expectCells(const std::vector<Leaf>& leaves, const std::vector<std::string>& cells,
                 double time_scale, double rel_tol, const char* output) {
  ASSERT_EQ(cells.size(), leaves.size()) << output;
  for (std::size_t i = 0; i < leaves.size(); ++i) {
    const Leaf& l = leaves[i];
    const std::string& c = cells[i];
    if (l.kind == Leaf::kText) {
      if (l.text == "null")
        EXPECT_TRUE(c == "null" || c.empty()) << output << " cell " << i << ": " << c;
      else
        EXPECT_EQ(c, l.text) << output << " cell " << i;
      continue;
    }
    const double want = l.kind == Leaf::kTime ? l.number * time_scale : l.number;
    const double got = c == "true" ? 1.0 : c == "false" ? 0.0 : parse(c);
    EXPECT_NEAR(got, want, std::abs(want) * rel_tol) << output << " cell " << i << ": " << c;
  }
}

std::vector<std::string> texts(const std::vector<Scalar>& scalars) {
  std::vector<std::string> t;
  for (const auto& s : scalars) t.push_back(s.text);
  return t;
}

// Unique, and plain identifiers (the exporters write list names with JsonWriter::plainKey).
void expectUniquePaths(const std::vector<Scalar>& scalars, const char* output) {
  std::set<std::string> paths;
  for (const auto& s : scalars) {
    EXPECT_TRUE(paths.insert(s.path).second) << output << " " << s.path;
    EXPECT_EQ(s.path.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                       "0123456789_.[]"),
              std::string::npos)
        << output << " " << s.path;
  }
}

TEST(Fields, LeavesAreDistinct) {
  const auto leaves = leavesOf(filled(true));
  std::set<double> numbers;
  for (const auto& l : leaves)
    if (l.kind == Leaf::kNumber && l.number != 1.0) {
      EXPECT_TRUE(numbers.insert(l.number).second) << l.number;
    }
  EXPECT_GE(leaves.size(), 57u);  // 57 in the list today
}

TEST(Fields, CtlJsonHasEveryListedField) {
  for (bool truth : {true, false}) {
    const pp::StateMessage s = filled(truth);
    auto scalars = flatten(pp::stateToJson(s));
    ASSERT_FALSE(scalars.empty());
    EXPECT_EQ(scalars.front().path, "type");
    scalars.erase(scalars.begin());
    expectUniquePaths(scalars, "ctl");
    expectCells(leavesOf(s), texts(scalars), 1.0, 1e-9, "ctl");  // time in us, %.10g
  }
}

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    cells.push_back(line.substr(start, comma - start));
    if (comma == std::string::npos) return cells;
    start = comma + 1;
  }
}

TEST(Fields, CsvHasEveryListedField) {
  const auto header = splitCsv(csvHeader<pp::StateMessage>());
  ASSERT_FALSE(header.empty());
  EXPECT_EQ(header.front(), "t_s");
  EXPECT_EQ(std::set<std::string>(header.begin(), header.end()).size(), header.size());
  for (bool truth : {true, false}) {
    const pp::StateMessage s = filled(truth);
    std::string row;
    appendCsvRow(row, 5000000, s);
    auto cells = splitCsv(row);
    ASSERT_EQ(cells.size(), header.size());
    EXPECT_EQ(cells.front(), "5");
    cells.erase(cells.begin());
    // The optional's presence column (truth_valid) and, when absent, its empty cells.
    const auto valid = std::find(header.begin(), header.end(), "truth_valid") - header.begin() - 1;
    ASSERT_GE(valid, 0);
    EXPECT_EQ(cells[static_cast<std::size_t>(valid)], truth ? "1" : "0");
    cells.erase(cells.begin() + valid);
    auto leaves = leavesOf(s);
    if (!truth) {
      // One null leaf stands for the absent truth; the CSV has one empty cell per its field.
      const std::size_t absent = cells.size() - (leaves.size() - 1);
      for (std::size_t i = 0; i < absent; ++i) EXPECT_EQ(cells[cells.size() - 1 - i], "");
      cells.resize(cells.size() - absent);
      leaves.pop_back();
    }
    expectCells(leaves, cells, 1e-6, 0.0, "csv");
  }
}

// A JSON Schema's leaves: every "properties" member that is not itself an object, as the
// dotted path of the message member it describes.
std::set<std::string> schemaLeaves(const std::string& schema_json) {
  std::set<std::string> leaves;
  for (const auto& s : flatten(schema_json)) {
    const std::string suffix = ".type";
    if (s.path.size() <= suffix.size() ||
        s.path.compare(s.path.size() - suffix.size(), suffix.size(), suffix) != 0 ||
        s.text == "object")
      continue;
    std::string p = s.path.substr(0, s.path.size() - suffix.size());
    for (std::size_t at; (at = p.find("properties.")) != std::string::npos;)
      p.erase(at, std::string("properties.").size());
    leaves.insert(p);
  }
  return leaves;
}

// The codec round trip of m gives back every listed leaf exactly.
template <class M>
void expectCodecCarriesEveryLeaf(const M& m, const std::string& label) {
  std::array<std::uint8_t, pp::kMaxDatagramBytes> buf{};
  const std::size_t n = pp::encodeUnsigned({}, m, buf);
  ASSERT_GT(n, 0u) << label;
  const auto d = pp::decodeUnsigned(std::span(buf.data(), n));
  ASSERT_TRUE(d.has_value()) << label;
  const auto leaves = leavesOf(m);
  const auto back = leavesOf(std::get<M>(d->message));
  ASSERT_EQ(back.size(), leaves.size()) << label;
  for (std::size_t i = 0; i < leaves.size(); ++i) {
    EXPECT_EQ(back[i].kind, leaves[i].kind) << label << " leaf " << i;
    EXPECT_EQ(back[i].number, leaves[i].number) << label << " leaf " << i;
    EXPECT_EQ(back[i].text, leaves[i].text) << label << " leaf " << i;
  }
}

TEST(Fields, TheCodecCarriesEveryListedField) {
  for (bool truth : {true, false})
    expectCodecCarriesEveryLeaf(filled(truth), truth ? "with truth" : "without truth");
}

TEST(Fields, McapMessageAndSchemaHaveEveryListedField) {
  const auto schema_leaves = schemaLeaves(jsonSchema<pp::StateMessage>("pingpose.State", nullptr));
  for (bool truth : {true, false}) {
    const pp::StateMessage s = filled(truth);
    std::string json;
    appendJson(json, 1234567890123456789ull, s);
    auto scalars = flatten(json);
    ASSERT_GE(scalars.size(), 2u);
    EXPECT_EQ(scalars[0].path, "timestamp.sec");
    EXPECT_EQ(scalars[1].path, "timestamp.nsec");
    expectUniquePaths(scalars, "mcap");
    std::vector<std::string> paths;
    for (const auto& x : scalars) paths.push_back(x.path);
    scalars.erase(scalars.begin(), scalars.begin() + 2);
    expectCells(leavesOf(s), texts(scalars), 1e-6, 0.0, "mcap");
    if (truth) {
      // truth's "type" is ["object","null"]: its flattened type entries are .type[0], [1].
      for (const auto& p : paths) EXPECT_TRUE(schema_leaves.count(p)) << p;
      EXPECT_EQ(schema_leaves.size(), paths.size());
    }
  }
}

// --- Heartbeat, Event, LinkStats, Ack and AutopilotStatus: the same checks, one typed test
// per output ---
template <class M>
class MessageFields : public ::testing::Test {};
using ListedMessages =
    ::testing::Types<pp::Heartbeat, pp::Event, pp::LinkStats, pp::Ack, pp::AutopilotStatus>;
TYPED_TEST_SUITE(MessageFields, ListedMessages);

TYPED_TEST(MessageFields, LeavesAreDistinct) {
  const auto leaves = leavesOf(filledMessage<TypeParam>());
  std::set<std::string> seen;
  for (const auto& l : leaves)
    if (l.kind == Leaf::kText || l.number != 1.0) {
      const std::string key = l.kind == Leaf::kText ? "t:" + l.text : std::to_string(l.number);
      EXPECT_TRUE(seen.insert(key).second) << key;
    }
  EXPECT_GE(leaves.size(), 3u);
}

TYPED_TEST(MessageFields, TheCodecCarriesEveryListedField) {
  expectCodecCarriesEveryLeaf(filledMessage<TypeParam>(), "");
}

TYPED_TEST(MessageFields, CsvHasEveryListedField) {
  const auto header = splitCsv(csvHeader<TypeParam>());
  ASSERT_FALSE(header.empty());
  EXPECT_EQ(header.front(), "t_s");
  EXPECT_EQ(std::set<std::string>(header.begin(), header.end()).size(), header.size());
  const TypeParam m = filledMessage<TypeParam>();
  std::string row;
  appendCsvRow(row, 5000000, m);
  auto cells = splitCsv(row);
  ASSERT_EQ(cells.size(), header.size());
  EXPECT_EQ(cells.front(), "5");
  cells.erase(cells.begin());
  expectCells(leavesOf(m), cells, 1e-6, 0.0, "csv");
}

TEST(Fields, CtlAckJsonHasEveryListedField) {
  const pp::Ack a = filledMessage<pp::Ack>();
  auto scalars = flatten(pp::ackToJson(a));
  ASSERT_FALSE(scalars.empty());
  EXPECT_EQ(scalars.front().path, "type");
  EXPECT_EQ(scalars.front().text, "ack");
  scalars.erase(scalars.begin());
  expectUniquePaths(scalars, "ctl ack");
  expectCells(leavesOf(a), texts(scalars), 1.0, 0.0, "ctl ack");
}

TEST(Fields, CtlAutopilotJsonHasEveryListedField) {
  const auto a = filledMessage<pp::AutopilotStatus>();
  auto scalars = flatten(pp::autopilotToJson(a));
  ASSERT_FALSE(scalars.empty());
  EXPECT_EQ(scalars.front().path, "type");
  EXPECT_EQ(scalars.front().text, "autopilot");
  scalars.erase(scalars.begin());
  expectUniquePaths(scalars, "ctl autopilot");
  expectCells(leavesOf(a), texts(scalars), 1.0, 0.0, "ctl autopilot");
  // pingpose-ctl status's "autopilot" object: the same fields without the type.
  auto fields = flatten(pp::autopilotFieldsToJson(a));
  expectCells(leavesOf(a), texts(fields), 1.0, 0.0, "ctl status autopilot");
}

// Events go out as foxglove.Log and acks share /pingpose/acks with command timeouts: their
// MCAP shapes are fixed by those, not by the list.
template <class M>
void expectMcapHasEveryListedField(const char* title) {
  const auto schema_leaves = schemaLeaves(jsonSchema<M>(title, nullptr));
  const M m = filledMessage<M>();
  std::string json;
  appendJson(json, 1234567890123456789ull, m);
  auto scalars = flatten(json);
  ASSERT_GE(scalars.size(), 2u);
  EXPECT_EQ(scalars[0].path, "timestamp.sec");
  EXPECT_EQ(scalars[1].path, "timestamp.nsec");
  expectUniquePaths(scalars, title);
  for (const auto& x : scalars) EXPECT_TRUE(schema_leaves.count(x.path)) << title << " " << x.path;
  EXPECT_EQ(schema_leaves.size(), scalars.size()) << title;
  scalars.erase(scalars.begin(), scalars.begin() + 2);
  expectCells(leavesOf(m), texts(scalars), 1e-6, 0.0, title);
}

TEST(Fields, McapHeartbeatLinkStatsAndAutopilotHaveEveryListedField) {
  expectMcapHasEveryListedField<pp::Heartbeat>("pingpose.Heartbeat");
  expectMcapHasEveryListedField<pp::LinkStats>("pingpose.LinkStats");
  expectMcapHasEveryListedField<pp::AutopilotStatus>("pingpose.AutopilotStatus");
}

}  // namespace
}  // namespace pingpose::session
