// icv::SettingError: a library names its settings, a tool names them its own way.
#include <gtest/gtest.h>

#include "icv/base/error.hpp"
#include "icv/base/json_reader.hpp"

namespace {

TEST(SettingError, WhatNamesTheSettingsAsTheLibraryDoes) {
  const icv::SettingError e({icv::Setting{"votes"}, " must be in [1, ", icv::Setting{"committee"}, "]"});
  EXPECT_STREQ(e.what(), "votes must be in [1, committee]");
  const icv::InputError& as_input = e;  // tools that know no settings still print one line
  EXPECT_STREQ(as_input.what(), "votes must be in [1, committee]");
}

TEST(SettingError, NamingReplacesEverySettingAndNothingElse) {
  const icv::SettingError e({"'{0}.json': ", icv::Setting{"max_evals"}, " and ", icv::Setting{"seed"}});
  EXPECT_EQ(e.naming([](const std::string& s) { return "<" + s + ">"; }),
            "'{0}.json': <max_evals> and <seed>");
}

TEST(SettingError, PrefixedKeepsTheSettings) {
  const icv::SettingError e =
      icv::SettingError({icv::Setting{"method"}, " 'x': bad"}).prefixed("model.json: ");
  EXPECT_STREQ(e.what(), "model.json: method 'x': bad");
  EXPECT_EQ(e.naming([](const std::string& s) { return "--" + s; }), "model.json: --method 'x': bad");
}

TEST(SettingError, JsonValueFailSettingSaysWhere) {
  const nlohmann::json doc = {{"members", 3}};
  const icv::JsonValue root(doc, "'run.ckpt'");
  try {
    root["members"].fail_setting({"made with another ", icv::Setting{"committee"}});
    FAIL() << "no throw";
  } catch (const icv::SettingError& e) {
    EXPECT_STREQ(e.what(), "'run.ckpt': members: made with another committee");
  }
}

}  // namespace
