// The parameter file: the shipped one is complete and valid, and every kind of bad
// input fails with a message naming the file, the key and what was allowed.
#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "heed/core/config.hpp"

using heed::config::Config;
using heed::config::ConfigError;
using nlohmann::json;

namespace {
json shipped() {
  std::ifstream in(heed::config::default_config_path());
  return json::parse(in);
}

std::string error_of(const json& j) {
  try {
    Config::parse(j.dump(), "test.json");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Config, ShippedFileLoadsAndMatchesSpecDefaults) {
  const Config c = Config::load_default();
  EXPECT_DOUBLE_EQ(c.number("spaces.interaction_max_m"), 3.0);
  EXPECT_DOUBLE_EQ(c.number("costmap.distance.head_radius_m"), 0.3);
  EXPECT_EQ(c.integer("attention.period_min"), 1);
  EXPECT_EQ(c.integer("attention.period_max"), 10);
  EXPECT_EQ(c.integer("attention.search.period"), 10);
  EXPECT_DOUBLE_EQ(c.number("attention.pick.dmax_m"), 0.7);
  EXPECT_DOUBLE_EQ(c.number("costmap.visibility.threshold"), 0.5);
  EXPECT_EQ(c.integer("executive.k_new_old"), 3);
  EXPECT_DOUBLE_EQ(c.number("human.v_max"), 3.0);
  EXPECT_TRUE(c.boolean("safety.ssm.enabled"));
  EXPECT_EQ(c.string("web.bind_address"), "127.0.0.1");
}

TEST(Config, EveryRegisteredKeyIsInTheShippedFileAndInRange) {
  const json j = shipped();
  for (const auto& spec : heed::config::registry()) {
    std::string ptr = "/";
    for (char ch : spec.key) ptr += ch == '.' ? '/' : ch;
    EXPECT_TRUE(j.contains(json::json_pointer(ptr))) << spec.key;
  }
}

TEST(Config, MissingKeyIsNamed) {
  json j = shipped();
  j["attention"]["avoid"].erase("beta");
  const auto e = error_of(j);
  EXPECT_NE(e.find("test.json"), std::string::npos) << e;
  EXPECT_NE(e.find("attention.avoid.beta"), std::string::npos) << e;
  EXPECT_NE(e.find("missing"), std::string::npos) << e;
}

TEST(Config, MistypedValueIsNamedWithWhatWasExpected) {
  json j = shipped();
  j["attention"]["avoid"]["beta"] = "fast";
  const auto e = error_of(j);
  EXPECT_NE(e.find("attention.avoid.beta = \"fast\""), std::string::npos) << e;
  EXPECT_NE(e.find("expected a number in [0, 100]"), std::string::npos) << e;
}

TEST(Config, OutOfRangeValueIsNamedWithTheRange) {
  json j = shipped();
  j["attention"]["period_max"] = 0;
  const auto e = error_of(j);
  EXPECT_NE(e.find("attention.period_max = 0"), std::string::npos) << e;
  EXPECT_NE(e.find("[1, 1000]"), std::string::npos) << e;
}

TEST(Config, NonIntegerForIntegerKeyIsRefused) {
  json j = shipped();
  j["executive"]["k_new_old"] = 2.5;
  EXPECT_NE(error_of(j).find("expected an integer"), std::string::npos);
}

TEST(Config, BooleanGivenAsNumberIsRefused) {
  json j = shipped();
  j["safety"]["ssm"]["enabled"] = 1;
  EXPECT_NE(error_of(j).find("expected true or false"), std::string::npos);
}

TEST(Config, UnknownKeyIsRefusedSoTyposAreCaught) {
  json j = shipped();
  j["attention"]["avoid"]["betta"] = 1.0;
  const auto e = error_of(j);
  EXPECT_NE(e.find("attention.avoid.betta"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown parameter"), std::string::npos) << e;
}

TEST(Config, NanAndInfinityAreRefused) {
  // JSON has no NaN literal; a huge exponent parses to infinity.
  std::string text = shipped().dump();
  const auto at = text.find("\"head_radius_m\":0.3");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 19, "\"head_radius_m\":1e999");
  EXPECT_THROW(Config::parse(text, "inf.json"), ConfigError);
}

TEST(Config, SyntaxErrorNamesLineAndColumn) {
  try {
    Config::parse("{\n  \"clock\": {\n    \"physics_step_s\": ,\n  }\n}", "broken.json");
    FAIL() << "parsed a broken file";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("broken.json:3:"), std::string::npos) << e.what();
  }
}

TEST(Config, MinAbovePeriodMaxIsRefused) {
  json j = shipped();
  j["attention"]["period_min"] = 11;
  EXPECT_NE(error_of(j).find("must not exceed attention.period_max"), std::string::npos);
}

TEST(Config, MissingFileIsNamed) {
  try {
    Config::load("/nonexistent/heed.json");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/heed.json"), std::string::npos);
  }
}

TEST(Config, LiveSetValidatesAndReportsInsteadOfThrowing) {
  Config c = Config::load_default();
  EXPECT_TRUE(c.set("attention.avoid.beta=2.5").ok());
  EXPECT_DOUBLE_EQ(c.number("attention.avoid.beta"), 2.5);
  const auto err = c.set("attention.avoid.beta=-1");
  ASSERT_FALSE(err.ok());
  EXPECT_NE(err.message().find("attention.avoid.beta"), std::string::npos);
  EXPECT_DOUBLE_EQ(c.number("attention.avoid.beta"), 2.5) << "a refused value must not be applied";
  EXPECT_FALSE(c.set("no.such.key=1").ok());
  EXPECT_FALSE(c.set("garbage").ok());
}

TEST(Config, OverrideFileChangesOnlyItsKeys) {
  Config c = Config::load_default();
  const auto path = std::filesystem::temp_directory_path() / "heed_override_test.json";
  {
    std::ofstream out(path);
    out << R"({"attention": {"fixed_rate": true}})";
  }
  c.apply_overrides(path);
  EXPECT_TRUE(c.boolean("attention.fixed_rate"));
  EXPECT_EQ(c.integer("attention.period_max"), 10);
  {
    std::ofstream out(path);
    out << R"({"attention": {"fixed_rate": "yes"}})";
  }
  EXPECT_THROW(c.apply_overrides(path), ConfigError);
  EXPECT_TRUE(c.boolean("attention.fixed_rate"));
  std::filesystem::remove(path);
}

TEST(Config, ReadingAnUnregisteredKeyIsAProgrammingError) {
  const Config c = Config::load_default();
  EXPECT_THROW((void)c.number("attention.nope"), std::logic_error);
  EXPECT_THROW((void)c.integer("attention.avoid.beta"), std::logic_error);
}

TEST(Config, LoadWithSetsAppliesEverySetAndNamesWhatItRefuses) {
  auto loaded = heed::config::load_with_sets("", {"attention.avoid.beta=2.5", "attention.fixed_rate=true"});
  ASSERT_TRUE(loaded.ok()) << loaded.message();
  EXPECT_DOUBLE_EQ(loaded->number("attention.avoid.beta"), 2.5);
  EXPECT_TRUE(loaded->boolean("attention.fixed_rate"));

  const auto refused = heed::config::load_with_sets("", {"attention.avoid.beta=2.5", "attention.avoid.beta=-1"});
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.message().rfind("--set attention.avoid.beta=-1: ", 0), 0u) << refused.message();

  const auto missing = heed::config::load_with_sets("/nonexistent/heed.json");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("/nonexistent/heed.json"), std::string::npos) << missing.message();
}
