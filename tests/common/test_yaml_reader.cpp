#include <gtest/gtest.h>

#include "pingpose/common/yaml_io.hpp"

namespace pingpose {
namespace {

struct Gains {
  double kp = 1, ki = 0;
  int n = 3;
  bool on = false;
};

Result<Gains> read(const std::string& text, const std::vector<std::string>& overrides = {}) {
  YAML::Node root = YAML::Load(text);
  for (const auto& o : overrides)
    if (auto e = applyOverride(root, o)) return Result<Gains>::failure(*e);
  Gains g;
  YamlReader r(root, "", "cfg.yaml");
  auto c = r.child("control").child("roll");
  c.number("kp", &g.kp, Range::atLeast(0.0));
  c.number("ki", &g.ki, Range::closed(0.0, 10.0));
  c.integer("n", &g.n, IntRange{1, 5});
  c.boolean("on", &g.on);
  r.finish();
  if (!r.ok()) return Result<Gains>::failure(r.error());
  return g;
}

TEST(YamlReader, MissingKeysKeepDefaults) {
  auto g = read("control:\n  roll:\n    kp: 2.5\n");
  ASSERT_TRUE(g.ok()) << g.error();
  EXPECT_DOUBLE_EQ(g->kp, 2.5);
  EXPECT_DOUBLE_EQ(g->ki, 0.0);
  EXPECT_EQ(g->n, 3);
}

TEST(YamlReader, ErrorsNameFileAndFullKey) {
  auto bad = read("control:\n  roll:\n    kp: -1\n");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().rfind("cfg.yaml: control.roll.kp: must be >=", 0), 0u) << bad.error();
  auto type = read("control:\n  roll:\n    kp: fast\n");
  ASSERT_FALSE(type.ok());
  EXPECT_NE(type.error().find("control.roll.kp: expected a number"), std::string::npos);
  auto unknown = read("control:\n  roll:\n    kq: 1\n");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().find("control.roll.kq: unknown key"), std::string::npos)
      << unknown.error();
  auto unknown_top = read("contrl:\n  roll:\n    kp: 1\n");
  ASSERT_FALSE(unknown_top.ok());
  EXPECT_NE(unknown_top.error().find("contrl: unknown key"), std::string::npos);
}

TEST(YamlReader, OverridesReplaceAndCreateKeys) {
  auto g =
      read("control:\n  roll:\n    kp: 2.5\n", {"control.roll.kp=0.8", "control.roll.on=true"});
  ASSERT_TRUE(g.ok()) << g.error();
  EXPECT_DOUBLE_EQ(g->kp, 0.8);
  EXPECT_TRUE(g->on);
  auto bad = read("control: {}\n", {"control.roll.kp"});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().find("KEY=VALUE"), std::string::npos);
}

}  // namespace
}  // namespace pingpose
