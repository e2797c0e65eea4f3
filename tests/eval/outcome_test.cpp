// How `heed eval` reads one run's result (read_outcome): a handover phase completes
// only with the twin's handover, a touch of the arm at rest is counted apart from the
// contacts beyond ISO/TS 15066's limits (and each judged contact is read), and a person who walked out before the phase completed is said first in
// the failure and counted.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "heed/eval/campaign.hpp"

namespace heed::eval {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

// A give trial's result as `heed run --json` writes it: pick and give done, with the
// given handover event (if any), contacts and who left.
json give_run(bool handover, long touches = 0, long violations = 0, json left = json::array()) {
  json events = json::array();
  if (handover) events.push_back({{"kind", "handover"}, {"source", "twin"}, {"detail", "robot gave box1 to p1/right"}, {"t", 30.0}});
  else events.push_back({{"kind", "release"}, {"source", "twin"}, {"detail", "robot released box1"}, {"t", 30.0}});
  json pfl = json::array();
  pfl.push_back({{"human", "p1"}, {"segment", "right_hand"}, {"region", "hands_fingers"}, {"robot_link", "lwr_link_7"},
                 {"object", "box1"}, {"kind", "transient"}, {"began_s", 29.5}, {"relative_speed_mps", 0.3},
                 {"robot_mass_kg", 4.2}, {"energy_j", 0.02}, {"permissible_energy_j", 0.5227}, {"ratio", 0.038},
                 {"permitted", true}});
  for (long i = 0; i < violations; ++i)
    pfl.push_back({{"human", "p1"}, {"segment", "head"}, {"region", "face"}, {"robot_link", "lwr_link_5"}, {"object", ""},
                   {"kind", "transient"}, {"began_s", 31.0}, {"relative_speed_mps", 0.1}, {"robot_mass_kg", nullptr},
                   {"energy_j", 0.01}, {"permissible_energy_j", 0.0}, {"ratio", nullptr}, {"permitted", false}});
  return json{{"success", violations == 0},
              {"failure", violations == 0 ? json(nullptr)
                                          : json(std::to_string(violations) + " contact(s) beyond ISO/TS 15066's limits")},
              {"duration_s", 40.0},
              {"tasks_completed", {"pick", "give"}},
              {"contacts", touches + violations},
              {"pfl_violations", violations},
              {"contacts_pfl", pfl},
              {"touches_at_rest", touches},
              {"humans_left", left},
              {"events", events},
              {"phases", json::array({{{"task", "give"}, {"ticks", 500}, {"start_s", 20.0}, {"duration_s", 10.0},
                                       {"activation_rate_dominant", 0.2}, {"activation_rate_avoid", 0.3},
                                       {"velocity_attenuation", 0.5}}})}};
}

TrialOutcome read(const json& run) {
  const fs::path file = fs::temp_directory_path() / ("heed-eval-outcome-" + std::to_string(::getpid()) + ".json");
  std::ofstream(file) << run.dump();
  TrialOutcome o;
  o.job.name = "p1-give-t1";
  o.job.phase = "give";
  o.run_json = file;
  read_outcome(o);
  fs::remove(file);
  return o;
}

TEST(EvalOutcome, AGiveCompletesOnlyWithTheTwinsHandover) {
  const auto handed = read(give_run(true));
  EXPECT_TRUE(handed.success) << handed.failure;
  EXPECT_TRUE(handed.phase.completed);
  const auto dropped = read(give_run(false));
  EXPECT_FALSE(dropped.success);
  EXPECT_FALSE(dropped.phase.completed);
  EXPECT_NE(dropped.failure.find("no handover in the twin"), std::string::npos) << dropped.failure;
}

TEST(EvalOutcome, TouchesAtRestAreCountedApartFromContactsBeyondTheLimits) {
  const auto touched = read(give_run(true, 2, 0));
  EXPECT_TRUE(touched.success) << touched.failure;
  EXPECT_EQ(touched.contacts, 0);
  EXPECT_EQ(touched.touches_at_rest, 2);
  ASSERT_EQ(touched.pfl_contacts.size(), 1u);
  EXPECT_EQ(touched.pfl_contacts[0].region, "hands_fingers");
  EXPECT_EQ(touched.pfl_contacts[0].by, "box1");  // the held object, not the link holding it
  EXPECT_DOUBLE_EQ(touched.pfl_contacts[0].ratio, 0.038);
  EXPECT_TRUE(touched.pfl_contacts[0].permitted);
  const auto hit = read(give_run(true, 1, 1));
  EXPECT_FALSE(hit.success);
  EXPECT_EQ(hit.contacts, 1);
  EXPECT_EQ(hit.touches_at_rest, 1);
  ASSERT_EQ(hit.pfl_contacts.size(), 2u);
  EXPECT_EQ(hit.pfl_contacts[1].by, "lwr_link_5");
  EXPECT_TRUE(std::isinf(hit.pfl_contacts[1].ratio));  // null: no transient contact permitted
  EXPECT_TRUE(std::isinf(hit.pfl_contacts[1].robot_mass_kg));
  EXPECT_FALSE(hit.pfl_contacts[1].permitted);
}

TEST(EvalOutcome, APersonWhoLeftBeforeThePhaseCompletedIsSaidFirst) {
  json run = give_run(false, 0, 0, json::array({{{"id", "p3"}, {"t_s", 75.5}}}));
  run["tasks_completed"] = {"pick", "place"};
  const auto left = read(run);
  EXPECT_FALSE(left.success);
  EXPECT_TRUE(left.person_left);
  EXPECT_EQ(left.failure.rfind("p3 left at 75.5 s; ", 0), 0u) << left.failure;
  // Leaving after the handover is not a failure.
  const auto after = read(give_run(true, 0, 0, json::array({{{"id", "p1"}, {"t_s", 35.0}}})));
  EXPECT_TRUE(after.success) << after.failure;
  EXPECT_FALSE(after.person_left);
}

}  // namespace
}  // namespace heed::eval
