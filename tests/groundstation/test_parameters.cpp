// The parameter manager's Qt-free parts without an agent: when get_schema is asked for, the
// schema's errors, value checks by type. (On the agent's real schema: test_agent_config.cpp.)
#include <gtest/gtest.h>

#include "pingpose/gs/config_sync.hpp"
#include "pingpose/gs/parameters.hpp"

namespace pingpose::gs {
namespace {

CommandUpdate schemaUpdate(std::uint64_t ticket, CommandUpdate::Phase phase,
                           protocol::AckStatus status = protocol::AckStatus::kDone) {
  CommandUpdate u;
  u.ticket = ticket;
  u.command_id = 100 + static_cast<std::uint32_t>(ticket);
  u.kind = protocol::CommandKind::kGetSchema;
  u.phase = phase;
  u.ack.kind = u.kind;
  u.ack.status = status;
  u.description = "get_schema";
  return u;
}

TEST(ConfigSync, SchemaPagesAreAskedOneAtATimeOncePerAgentSession) {
  ConfigSync sync;
  CommandTracker commands;
  SchemaPages pages;
  LinkStatus l;
  l.state = LinkStatus::State::kConnected;
  EXPECT_FALSE(sync.schemaDue(l, commands, pages));  // no session yet
  l.session_id = 7;
  ASSERT_EQ(sync.schemaDue(l, commands, pages), 0);
  sync.schemaSent(1);
  commands.apply(schemaUpdate(1, CommandUpdate::Phase::kSent));
  EXPECT_FALSE(sync.schemaDue(l, commands, pages));  // in flight
  commands.apply(schemaUpdate(1, CommandUpdate::Phase::kTimedOut));
  ASSERT_EQ(sync.schemaDue(l, commands, pages), 0);  // no answer: again
  sync.schemaSent(2);
  commands.apply(schemaUpdate(2, CommandUpdate::Phase::kSent));
  commands.apply(schemaUpdate(2, CommandUpdate::Phase::kAck));
  const std::string key = "keys:\n  - {key: a, type: number, default: 1, description: d}\n";
  ASSERT_FALSE(pages.add("schema_version: 1\npage: 0\npages: 3\n" + key));
  ASSERT_EQ(sync.schemaDue(l, commands, pages), 1);
  ASSERT_FALSE(pages.add("schema_version: 1\npage: 2\npages: 3\n" + key));
  EXPECT_EQ(sync.schemaDue(l, commands, pages), 1);
  ASSERT_FALSE(pages.add("schema_version: 1\npage: 1\npages: 3\n" + key));
  EXPECT_TRUE(pages.complete());
  EXPECT_EQ(pages.specs().size(), 3u);
  EXPECT_FALSE(sync.schemaDue(l, commands, pages));  // complete
  // Another run that has no schema: refused, and not asked again in that session.
  l.session_id = 8;
  pages.clear();
  ASSERT_EQ(sync.schemaDue(l, commands, pages), 0);
  sync.schemaSent(3);
  commands.apply(schemaUpdate(3, CommandUpdate::Phase::kSent));
  commands.apply(schemaUpdate(3, CommandUpdate::Phase::kAck, protocol::AckStatus::kRejected));
  EXPECT_FALSE(sync.schemaDue(l, commands, pages));
  l.session_id = 9;
  EXPECT_EQ(sync.schemaDue(l, commands, pages), 0);
  l.state = LinkStatus::State::kLost;
  EXPECT_FALSE(sync.schemaDue(l, commands, pages));
}

TEST(Parameters, SchemaPagesRestartOnAnotherPageCount) {
  SchemaPages pages;
  const std::string key = "keys:\n  - {key: a, type: number, default: 1, description: d}\n";
  ASSERT_FALSE(pages.add("schema_version: 1\npage: 0\npages: 2\n" + key));
  ASSERT_FALSE(pages.add("schema_version: 1\npage: 0\npages: 3\n" + key));
  EXPECT_EQ(pages.missing(), 1);
  EXPECT_EQ(pages.add("schema_version: 1\npage: 3\npages: 3\n" + key),
            "configuration schema: page 3 of 3");
  EXPECT_TRUE(pages.add("schema_version: 1\npage: 1\npages: 3\nkeys: 5\n").has_value());
}

TEST(Parameters, SchemaErrorsNameTheEntry) {
  EXPECT_EQ(parseSchema("keys: []\n").error(), "configuration schema: no schema_version");
  EXPECT_EQ(parseSchema("schema_version: 2\nkeys: []\n").error(),
            "configuration schema: schema_version 2 is not 1");
  EXPECT_EQ(parseSchema("schema_version: 1\nkeys:\n  - {key: a, default: 1}\n").error(),
            "configuration schema: keys[0]: needs key, type and default");
  auto ok = parseSchema(
      "schema_version: 1\nkeys:\n  - {key: a.b_m, type: vector3, unit: m, min: -1, max: 1, "
      "default: [0, 0, 1], description: d}\n");
  ASSERT_TRUE(ok) << ok.error();
  EXPECT_EQ(ok.value()[0].default_value, "[0, 0, 1]");
}

ParamSpec spec(const char* key, const char* type, std::optional<double> min = {},
               std::optional<double> max = {}, const char* range = "") {
  ParamSpec s;
  s.key = key;
  s.type = type;
  s.min = min;
  s.max = max;
  s.range = range;
  return s;
}

TEST(Parameters, ValuesAreCheckedByType) {
  ParamSpec v = spec("a.v", "vector3", -1.0, 1.0, "must be in [-1, 1]");
  EXPECT_FALSE(checkValue(v, "[0, 0.5, -1]"));
  EXPECT_EQ(checkValue(v, "[0, 2, 0]"), "a.v: each must be in [-1, 1], not 2");
  EXPECT_EQ(checkValue(v, "1"), "a.v: expected a list like [1, 2, 3], not '1'");
  ParamSpec l = spec("a.cpus", "integer_list", 0.0, 1023.0);
  EXPECT_FALSE(checkValue(l, "[]"));
  EXPECT_EQ(checkValue(l, "[1.5]"), "a.cpus: expected numbers in the list, not '1.5'");
  ParamSpec b = spec("a.on", "boolean");
  EXPECT_EQ(checkValue(b, "yes please"), "a.on: expected true or false, not 'yes please'");
  ParamSpec n = spec("a.x", "number", 0.0, std::nullopt, "must be > 0");
  n.min_open = true;
  EXPECT_EQ(checkValue(n, "0"), "a.x: must be > 0, not 0");
  EXPECT_EQ(checkValue(n, "abc"), "a.x: expected a number, not 'abc'");
  EXPECT_EQ(checkValue(n, ".nan"), "a.x: must be > 0, not .nan");
  ParamSpec u = spec("a.seed", "unsigned");
  EXPECT_EQ(checkValue(u, "-1"), "a.seed: must be >= 0, not -1");
  EXPECT_TRUE(sameValue("1", "1.0"));
  EXPECT_TRUE(sameValue("[0,0,1]", "[0, 0, 1.0]"));
  EXPECT_TRUE(sameValue("\"\"", ""));
  EXPECT_TRUE(sameValue("0.45", "0.44999998807907104"));  // the f32 the link carried
  EXPECT_FALSE(sameValue("0.45", "0.46"));
  EXPECT_FALSE(sameValue("sim", "none"));
}

}  // namespace
}  // namespace pingpose::gs
