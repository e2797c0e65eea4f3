// The simulated participants of the paper's second experiment: every trial's
// document validates, is reproducible from its seed, and the five participants'
// habits show in the timelines they produce.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "heed/twin/participants.hpp"

namespace heed::twin {
namespace {

struct TimelineStats {
  double arrival_speed = 0;   // speed of the first walk_to
  int look_aways = 0;
  int reaches = 0;
  int walk_legs = 0;
  double stand_distance = 0;  // distance of the last walk_to target before leave
};

TimelineStats stats_of(const Scenario& s) {
  TimelineStats out;
  const auto& human = s.humans.at(0);
  bool first_walk = true;
  for (const auto& a : human.timeline) {
    if (a.kind == ActionKind::WalkTo) {
      if (first_walk) out.arrival_speed = a.speed;
      first_walk = false;
      ++out.walk_legs;
      out.stand_distance = std::hypot(a.target_xy[0], a.target_xy[1]);
    }
    if (a.kind == ActionKind::LookAway) ++out.look_aways;
    if (a.kind == ActionKind::Reach) ++out.reaches;
  }
  return out;
}

TEST(Participants, FiveWithDistinctIdsAndHabits) {
  const auto& people = paper_participants();
  ASSERT_EQ(people.size(), 5u);
  std::set<std::string> ids;
  for (const auto& p : people) {
    ids.insert(p.id);
    EXPECT_FALSE(p.description.empty());
  }
  EXPECT_EQ(ids.size(), 5u);
}

TEST(Participants, EveryTrialDocumentValidatesAndExpectsItsPhase) {
  const std::uint64_t seed = 20140101;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  for (const auto& p : paper_participants())
    for (const auto phase : kTrialPhases)
      for (int trial = 1; trial <= 4; ++trial) {
        const auto doc = participant_scenario(p, phase, trial, seed);
        ASSERT_TRUE(doc.ok()) << doc.name << ": " << doc.scenario.message() << "\n" << doc.json;
        const Scenario& s = *doc.scenario;
        EXPECT_EQ(s.name, doc.name);
        ASSERT_TRUE(s.expect.has_value());
        EXPECT_EQ(s.expect->tasks, doc.expected_tasks);
        EXPECT_EQ(doc.expected_tasks.back(), std::string(to_string(phase))) << doc.name;
        ASSERT_EQ(s.humans.size(), 1u);
        EXPECT_EQ(s.humans[0].id, p.id);
        // Everyone starts in the far workspace and ends by leaving.
        const double start = std::hypot(s.humans[0].start_xy[0], s.humans[0].start_xy[1]);
        EXPECT_GT(start, 3.0);
        EXPECT_LE(start, 5.0);
        EXPECT_EQ(s.humans[0].timeline.back().kind, ActionKind::Leave) << doc.name;
        for (const auto& a : s.humans[0].timeline) EXPECT_LT(a.t, s.duration_limit_s) << doc.name;
      }
}

TEST(Participants, SameSeedSameDocumentOtherSeedOtherDocument) {
  const auto& p = paper_participants()[2];
  const auto a = participant_scenario(p, TrialPhase::Give, 3, 7);
  const auto b = participant_scenario(p, TrialPhase::Give, 3, 7);
  const auto c = participant_scenario(p, TrialPhase::Give, 3, 8);
  const auto d = participant_scenario(p, TrialPhase::Give, 4, 7);
  EXPECT_EQ(a.json, b.json);
  EXPECT_NE(a.json, c.json);
  EXPECT_NE(a.json, d.json);
  EXPECT_EQ(trial_seed(p.id, TrialPhase::Give, 3, 7), static_cast<std::uint64_t>(a.scenario->seed));
}

TEST(Participants, HabitsShowInTheTimelines) {
  // Averages over many trials: the brisk one walks faster than the hesitant one, the
  // distracted one looks away more than the brisk one, the fidgety one reaches, the
  // cautious one stands further back at a handover than the fidgety one.
  const std::uint64_t seed = 99;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::map<std::string, TimelineStats> sum;
  const int trials = 20;
  for (const auto& p : paper_participants())
    for (int trial = 1; trial <= trials; ++trial)
      for (const auto phase : {TrialPhase::Give, TrialPhase::Receive}) {
        const auto doc = participant_scenario(p, phase, trial, seed);
        ASSERT_TRUE(doc.ok()) << doc.scenario.message();
        const auto st = stats_of(*doc.scenario);
        auto& acc = sum[p.id];
        acc.arrival_speed += st.arrival_speed;
        acc.look_aways += st.look_aways;
        acc.reaches += st.reaches;
        acc.walk_legs += st.walk_legs;
      }
  EXPECT_GT(sum["p1"].arrival_speed, 1.5 * sum["p2"].arrival_speed);
  EXPECT_GT(sum["p3"].look_aways, 2 * sum["p1"].look_aways);
  EXPECT_GT(sum["p4"].reaches, 10 * std::max(1, sum["p1"].reaches));
  EXPECT_EQ(sum["p1"].reaches, 0);
  EXPECT_GT(sum["p2"].walk_legs, sum["p1"].walk_legs);  // stops on the way in

  double close = 0, far = 0;
  for (int trial = 1; trial <= trials; ++trial) {
    const auto d4 = participant_scenario(paper_participants()[3], TrialPhase::Give, trial, seed);
    const auto d5 = participant_scenario(paper_participants()[4], TrialPhase::Give, trial, seed);
    ASSERT_TRUE(d4.ok() && d5.ok());
    // The stand point is the walk_to just before the turn.
    for (const auto* d : {&d4, &d5}) {
      const auto& tl = d->scenario->humans[0].timeline;
      double stand = 0;
      for (const auto& a : tl) {
        if (a.kind == ActionKind::Turn) break;
        if (a.kind == ActionKind::WalkTo) stand = std::hypot(a.target_xy[0], a.target_xy[1]);
      }
      (d == &d4 ? close : far) += stand;
    }
  }
  EXPECT_LT(close / trials, far / trials - 0.1);
  EXPECT_GE(close / trials, 0.95);
}

}  // namespace
}  // namespace heed::twin
