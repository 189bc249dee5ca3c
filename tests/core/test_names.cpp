// Names that become paths (is_safe_name) and the "did you mean" of error messages (closest_name).
#include <gtest/gtest.h>

#include "core/names.h"

namespace hocc {
namespace {

TEST(Names, SafeNamesStayInsideTheirFolder) {
  for (const char* ok : {"c0", "home_01", "a.b-c", "X"}) EXPECT_TRUE(is_safe_name(ok)) << ok;
  for (const char* bad : {"", ".", "..", ".hidden", "a/b", "../up", "a b", "é"}) EXPECT_FALSE(is_safe_name(bad)) << bad;
  EXPECT_FALSE(is_safe_name(std::string(65, 'a')));
}

TEST(Names, TheClosestNameIsOneOrTwoEditsAwayOrNone) {
  const std::vector<std::string> cmds = {"info", "simulate", "annotate", "eval", "merge", "run", "train", "predict"};
  EXPECT_EQ(closest_name("simulat", cmds), "simulate");  // a letter missing
  EXPECT_EQ(closest_name("trian", cmds), "train");       // two letters swapped
  EXPECT_EQ(closest_name("annnotate", cmds), "annotate");
  EXPECT_EQ(closest_name("evl", cmds), "eval");
  EXPECT_EQ(closest_name("report", cmds), "");  // nothing near
  EXPECT_EQ(closest_name("xyz", cmds), "");
  EXPECT_EQ(closest_name("posse", {"poses", "fidelity", "fidelity_stride"}), "poses");
  EXPECT_EQ(closest_name("anything", {}), "");
}

}  // namespace
}  // namespace hocc
