#include "mpcde/runtime/config.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

using mpcde::ConfigError;
using mpcde::ConfigNode;

namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ConfigNode, ReadsNestedValues) {
  auto root = ConfigNode::load_string("a: 1.5\nb: {c: [1, 2, 3], d: hello}\n", "x.yaml");
  EXPECT_DOUBLE_EQ(root.get<double>("a"), 1.5);
  auto b = root.child("b");
  EXPECT_EQ(b.get<std::vector<double>>("c").size(), 3u);
  EXPECT_EQ(b.get<std::string>("d"), "hello");
  EXPECT_EQ(root.get_or<int>("missing", 7), 7);
  EXPECT_NO_THROW(b.finish());
  EXPECT_NO_THROW(root.finish());
}

TEST(ConfigNode, UnknownKeyNamesFileLineAndKey) {
  auto root = ConfigNode::load_string("name: x\nworld:\n  bounds: 1\n  obstacels: []\n", "s.yaml");
  root.get<std::string>("name");
  auto world = root.child("world");
  world.get<int>("bounds");
  EXPECT_EQ(error_of([&] { world.finish(); }), "s.yaml:4: key 'world.obstacels': unknown key");
}

TEST(ConfigNode, WrongTypeNamesExpectedType) {
  auto root = ConfigNode::load_string("rate_hz: fast\n", "p.yaml");
  EXPECT_EQ(error_of([&] { root.get<double>("rate_hz"); }),
            "p.yaml:1: key 'rate_hz': expected a number");
}

TEST(ConfigNode, MissingRequiredKey) {
  auto root = ConfigNode::load_string("a: 1\n", "p.yaml");
  EXPECT_EQ(error_of([&] { root.get<double>("b"); }), "p.yaml:1: key 'b': missing (required)");
}

TEST(ConfigNode, MissingFileAndBadYaml) {
  EXPECT_EQ(error_of([] { ConfigNode::load_file("/nonexistent/p.yaml"); }),
            "/nonexistent/p.yaml: cannot open the file");
  EXPECT_NE(error_of([] { ConfigNode::load_string("a: [1, 2\n", "bad.yaml"); }).find("bad.yaml:"),
            std::string::npos);
  EXPECT_NE(error_of([] { ConfigNode::load_string("- 1\n- 2\n", "list.yaml"); }).find("mapping"),
            std::string::npos);
}

TEST(ConfigNode, ListItemsCarryTheirIndexInErrors) {
  auto root = ConfigNode::load_string("drones:\n  - {id: 1}\n  - {id: two}\n", "s.yaml");
  auto drones = root.list("drones");
  ASSERT_EQ(drones.size(), 2u);
  EXPECT_EQ(drones[0].get<int>("id"), 1);
  EXPECT_EQ(error_of([&] { drones[1].get<int>("id"); }),
            "s.yaml:3: key 'drones[1].id': expected an integer");
}

TEST(ConfigNode, OverridesEditNestedKeysBeforeReading) {
  auto root = ConfigNode::load_string_with_overrides(
      "comm: {model: denied}\nvehicle: {max_vel: 1.0}\n", "s.yaml",
      {"comm.model=fov", "vehicle.max_vel=2.5", "camera.width=320"}, "--set");
  EXPECT_EQ(root.child("comm").get<std::string>("model"), "fov");
  EXPECT_DOUBLE_EQ(root.child("vehicle").get<double>("max_vel"), 2.5);
  EXPECT_EQ(root.child("camera").get<int>("width"), 320);
  EXPECT_EQ(error_of([] {
              ConfigNode::load_string_with_overrides("a: 1\n", "s.yaml", {"a.b=2"}, "--set");
            }),
            "--set: key 'a.b': 'a' is not a mapping");
}
