// icv_tools::FlagNames: a library setting told by the flag that set it.
#include <gtest/gtest.h>

#include "../../tools/common/flag_names.hpp"

namespace {

TEST(FlagNames, ASettingIsItsFlagWithDashesUnlessToldOtherwise) {
  const icv_tools::FlagNames flags{{"min_training_mcc", "--min-mcc"}};
  EXPECT_EQ(flags.flag("nodes"), "--nodes");
  EXPECT_EQ(flags.flag("mutation_rate"), "--mutation-rate");
  EXPECT_EQ(flags.flag("min_training_mcc"), "--min-mcc");
}

TEST(FlagNames, MessageIsTheLibraryMessageInTheToolsWords) {
  const icv::SettingError e(
      {icv::Setting{"votes"}, " must be in [1, ", icv::Setting{"committee"}, "] (or 0: more than half)"});
  EXPECT_EQ(icv_tools::FlagNames{}.message(e), "--votes must be in [1, --committee] (or 0: more than half)");
}

}  // namespace
