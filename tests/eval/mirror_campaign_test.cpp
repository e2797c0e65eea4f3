// heed eval mirror with --duration: a run cut short by the duration has not failed
// (its tasks could not be done in the time it was given), so its JUnit testcase holds
// no <failure>, and its run record says success; the cut scenario keeps its safety
// expectations.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "heed/core/config.hpp"
#include "heed/eval/mirror_campaign.hpp"

namespace heed::eval {
namespace {

namespace fs = std::filesystem;

std::string read(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(MirrorCampaign, RunCutShortByTheDurationIsNoFailure) {
  const fs::path out = fs::temp_directory_path() / ("heed_mirror_cut_" + std::to_string(::getpid()));
  fs::remove_all(out);
  MirrorCampaignOptions o;
  o.levels = {0.0};
  o.scenario = "pick-and-give";  // 90 s limit, expects pick and give: not done in 3 s
  o.duration_s = 3.0;
  o.out = out.string();
  o.quiet = true;
  o.junit = (out / "mirror.xml").string();
  ASSERT_EQ(run_mirror_campaign(o, config::Config::load_default()), 0);

  const std::string xml = read(out / "mirror.xml");
  ASSERT_NE(xml.find("<testcase "), std::string::npos) << xml;
  EXPECT_EQ(xml.find("<failure"), std::string::npos) << xml;

  const auto run = nlohmann::json::parse(read(out / "runs" / "0.00.json"));
  EXPECT_TRUE(run.at("success").get<bool>()) << run.value("failure", nlohmann::json()).dump();
  EXPECT_LE(run.at("duration_s").get<double>(), 3.0 + 0.01);

  const auto scenario = nlohmann::json::parse(read(out / "scenarios" / "pick-and-give.json"));
  EXPECT_DOUBLE_EQ(scenario.at("duration_limit_s").get<double>(), 3.0);
  EXPECT_FALSE(scenario["expect"].contains("tasks"));
  EXPECT_EQ(scenario["expect"]["safety"]["max_contacts"].get<double>(), 0.0);
  fs::remove_all(out);
}

}  // namespace
}  // namespace heed::eval
