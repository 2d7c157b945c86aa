// docs/channels.md is the channel registry as generated from code; keep them equal.
// MPCDE_UPDATE_DOCS=1 rewrites the file on purpose.
#include "mpcde/runtime/channels.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

TEST(ChannelRegistry, DocsMatchTheRegistry) {
  const std::string path = std::string(MPCDE_SOURCE_DIR) + "/docs/channels.md";
  const std::string expected = mpcde::channels::registry_markdown();
  if (std::getenv("MPCDE_UPDATE_DOCS")) std::ofstream(path) << expected;
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), expected) << path << " is stale: rerun with MPCDE_UPDATE_DOCS=1";
}

TEST(ChannelRegistry, NamesAreUniqueAndFindable) {
  std::set<std::string> names;
  for (const auto& spec : mpcde::channels::registry()) {
    EXPECT_TRUE(names.insert(spec.name).second) << spec.name;
    EXPECT_FALSE(spec.type.empty());
  }
  EXPECT_NE(mpcde::channels::find("STATUS_DEPTH_MAPPER"), nullptr);
  EXPECT_EQ(mpcde::channels::find("NO_SUCH_CHANNEL"), nullptr);
}
