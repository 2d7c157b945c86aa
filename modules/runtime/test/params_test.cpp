#include "mpcde/runtime/params.hpp"

#include <gtest/gtest.h>

using mpcde::ConfigError;
using mpcde::ConfigNode;
using mpcde::ParamSet;

namespace {

struct Example {
  double resolution_m = 0.1;
  int rays = 72;
  bool enabled = true;
  std::string mode = "full";
  void declare(ParamSet& p) {
    p.add("resolution_m", resolution_m, "m", 0.02, 1.0, "cell size")
        .add("rays", rays, "", 1, 1000, "rays per sector")
        .add("enabled", enabled, "switch")
        .add("mode", mode, {"full", "baseline"}, "planner variant");
  }
};

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ParamSet, LoadsValuesAndOverrides) {
  Example e;
  ParamSet set("example");
  e.declare(set);
  set.load(ConfigNode::load_string("resolution_m: 0.2\nmode: baseline\n", "e.yaml"));
  EXPECT_DOUBLE_EQ(e.resolution_m, 0.2);
  EXPECT_EQ(e.mode, "baseline");
  set.apply_override("rays=36", "--set");
  EXPECT_EQ(e.rays, 36);
  set.apply_override("enabled=false", "--set");
  EXPECT_FALSE(e.enabled);
}

TEST(ParamSet, YamlHoldsTheValuesNowAndReadsBackToThem) {
  Example e;
  ParamSet set("example");
  e.declare(set);
  set.load(ConfigNode::load_string("resolution_m: 0.1234567890123\nrays: 36\nenabled: false\n", "e.yaml"));
  e.mode = "baseline";
  EXPECT_EQ(set.yaml(2),
            "  resolution_m: 0.1234567890123  # m\n"
            "  rays: 36\n"
            "  enabled: false\n"
            "  mode: \"baseline\"\n");

  Example copy;
  copy.resolution_m = 0.5;
  ParamSet again("example");
  copy.declare(again);
  again.load(ConfigNode::load_string(set.yaml(), "params.yaml"));
  EXPECT_EQ(copy.resolution_m, e.resolution_m);  // to the bit
  EXPECT_EQ(copy.rays, 36);
  EXPECT_FALSE(copy.enabled);
  EXPECT_EQ(copy.mode, "baseline");
}

TEST(ParamSet, RejectsUnknownKeyWithLine) {
  Example e;
  ParamSet set("example");
  e.declare(set);
  EXPECT_EQ(error_of([&] {
              set.load(ConfigNode::load_string("rays: 10\nresolution: 0.2\n", "e.yaml"));
            }),
            "e.yaml:2: key 'resolution': unknown parameter of example");
  EXPECT_EQ(e.rays, 72) << "a bad file must change nothing";
}

TEST(ParamSet, RejectsWrongTypeAndRange) {
  Example e;
  ParamSet set("example");
  e.declare(set);
  EXPECT_EQ(error_of([&] { set.load(ConfigNode::load_string("rays: many\n", "e.yaml")); }),
            "e.yaml:1: key 'rays': expected an integer");
  EXPECT_EQ(error_of([&] { set.load(ConfigNode::load_string("resolution_m: 5\n", "e.yaml")); }),
            "e.yaml:1: key 'resolution_m': value 5 out of range [0.02, 1] m");
  EXPECT_EQ(error_of([&] { set.load(ConfigNode::load_string("mode: other\n", "e.yaml")); }),
            "e.yaml:1: key 'mode': 'other' is not one of: full, baseline");
  EXPECT_EQ(error_of([&] { set.apply_override("rays", "--set"); }),
            "--set: 'rays': expected KEY=VALUE");
  EXPECT_DOUBLE_EQ(e.resolution_m, 0.1);
}

TEST(ParamSet, MarkdownListsEveryParameterWithUnitAndRange) {
  Example e;
  ParamSet set("example");
  e.declare(set);
  const std::string md = set.markdown();
  EXPECT_NE(md.find("| `resolution_m` | 0.1 | m | [0.02, 1] | cell size |"), std::string::npos);
  EXPECT_NE(md.find("| `mode` | full |  | full \\| baseline | planner variant |"), std::string::npos);
}
