// Target commitment (behaviours/common.hpp), AVOID with several people
// (behaviours/avoid.cpp) and recovery from failed tasks (task_recovery.hpp, the
// executive), each as a scenario of the parameters that returns its failed
// expectations, as task_sequencer_test.cpp does for the task layer.
//
// The scenes are fixed numbers (cost differences, distances, times); the parameters
// come from config/heed.json. The sensitivity test shifts each parameter these units
// introduced by -20 % and +20 % (an integer by at least 1; the boolean is flipped)
// and checks that some scenario's expectations then fail: each parameter decides an
// asserted behaviour, not only its own value.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "heed/controller/attention_system.hpp"
#include "heed/controller/behaviours.hpp"
#include "heed/controller/task_recovery.hpp"
#include "heed/core/config.hpp"
#include "scene.hpp"

namespace heed::controller {
namespace {

using Failures = std::vector<std::string>;

struct Params {
  AttentionParams attention;
  ExecutiveParams executive;
};

Params defaults() {
  return {test::project_params(), ExecutiveParams::from_config(test::project_config())};
}

void expect_true(Failures& f, const std::string& what, bool ok) {
  if (!ok) f.push_back(what);
}

std::string describe(const Failures& f) {
  std::ostringstream s;
  for (const auto& x : f) s << "\n  " << x;
  return s.str();
}

// One activation (the behaviour's perceptual schema runs) on `facts`.
void sense(Behaviour& b, const msg::SpatialFacts& facts) {
  for (int i = 0; i < 1000 && !b.tick(facts, false); ++i) {
  }
}

// --- target commitment -------------------------------------------------------------

// PICK between two free objects. The scene's numbers: noise makes the other object
// better by 0.09 (below the 0.1 margin), a real change by 0.11 (above it), for three
// sensings (executive.n_confirm); the kept object taken gives way at once.
Failures pick_keeps_its_object(const Params& p) {
  Failures f;
  auto b = make_pick(p.attention);
  const auto scene = [](double a_cost, double b_cost, std::string b_holder = "") {
    msg::SpatialFacts facts;
    facts.objects = {test::object("boxa", 0.4, a_cost), test::object("boxb", 0.4, b_cost, std::move(b_holder))};
    return facts;
  };
  sense(*b, scene(0.20, 0.25));
  expect_true(f, "the more reachable object first", b->state().target_object == "boxa");
  for (int i = 0; i < 10; ++i) {
    sense(*b, scene(0.20, 0.20 - 0.09));
    if (b->state().target_object != "boxa") {
      f.push_back("noise (better by 0.09) moved the target at sensing " + std::to_string(i));
      break;
    }
  }
  for (int i = 1; i <= 3; ++i) {
    sense(*b, scene(0.20, 0.20 - 0.11));
    const bool switched = b->state().target_object == "boxb";
    if (i < 3 && switched) f.push_back("switched to the better object after only " + std::to_string(i) + " sensings");
    if (i == 3 && !switched) f.push_back("the better object (by 0.11) not taken on the third sensing");
  }
  // boxb, now the target, taken by a person: back to boxa at once.
  sense(*b, scene(0.20, 0.20 - 0.11, "alice/left"));
  expect_true(f, "a target taken gives way at once", b->state().target_object == "boxa");
  return f;
}

// PLACE between two place targets, with the same numbers.
Failures place_keeps_its_target(const Params& p) {
  Failures f;
  auto b = make_place(p.attention);
  const auto scene = [](double basket_cost, double shelf_cost) {
    msg::SpatialFacts facts;
    facts.targets = {test::target("basket", 0.4, basket_cost), test::target("shelf", 0.4, shelf_cost)};
    return test::holding(facts, "cup");
  };
  sense(*b, scene(0.20, 0.25));
  expect_true(f, "the more reachable target first", b->state().target_object == "basket");
  for (int i = 0; i < 10; ++i) {
    sense(*b, scene(0.20, 0.20 - 0.09));
    if (b->state().target_object != "basket") {
      f.push_back("noise (better by 0.09) moved the place target at sensing " + std::to_string(i));
      break;
    }
  }
  for (int i = 1; i <= 3; ++i) {
    sense(*b, scene(0.20, 0.20 - 0.11));
    const bool switched = b->state().target_object == "shelf";
    if (i < 3 && switched) f.push_back("switched place target after only " + std::to_string(i) + " sensings");
    if (i == 3 && !switched) f.push_back("the better place target not taken on the third sensing");
  }
  return f;
}

// GIVE between two humans' hands: the same margin rule on N_confirm sensings.
Failures give_keeps_its_hand(const Params& p) {
  Failures f;
  auto b = make_give(p.attention);
  const auto scene = [](double erin_left, double bob_right) {
    msg::SpatialFacts facts;
    auto erin = test::human("erin", 1.5);
    erin.hands = {test::hand(erin_left, 0.8), test::hand(0.9, 0.8)};
    auto bob = test::human("bob", 1.8);
    bob.hands = {test::hand(0.9, 1.0), test::hand(bob_right, 1.0)};
    facts.humans = {erin, bob};
    return test::holding(facts, "cup");
  };
  sense(*b, scene(0.20, 0.25));
  expect_true(f, "erin's hand first", b->state().target_human == "erin");
  for (int i = 0; i < 10; ++i) {
    sense(*b, scene(0.20, 0.20 - 0.09));
    if (b->state().target_human != "erin") {
      f.push_back("noise moved the hand at sensing " + std::to_string(i));
      break;
    }
  }
  for (int i = 1; i <= 3; ++i) {
    sense(*b, scene(0.20, 0.20 - 0.11));
    const bool switched = b->state().target_human == "bob" && b->state().target_hand == 1;
    if (i < 3 && switched) f.push_back("switched hand after only " + std::to_string(i) + " sensings");
    if (i == 3 && !switched) f.push_back("bob's better hand not taken on the third sensing");
  }
  return f;
}

// --- AVOID with several people -------------------------------------------------------

msg::HumanFacts person_at(std::string id, double x, double y, double visibility) {
  auto h = test::human(std::move(id), std::hypot(x, y), visibility);
  h.pelvis = {x, y, 0.0};
  return h;
}

// The arm's remaining path is one tcp point at (0.5, -0.2). A bystander 1.0 m from it
// (1.3 m from the base) who looks away slows the arm to 50-60 % (visibility cost 0.9),
// and the arm reaches full attenuation-free speed with them looking; one 0.8 m from
// the path (within reach of it) stops it; so does the task's own human anywhere, and
// anyone in the proximity space.
Failures avoid_stops_only_for_people_the_arm_could_meet(const Params& p) {
  Failures f;
  const std::vector<msg::Vec3> path = {{0.5, -0.2, 0.1}};
  BehaviourContext context;
  context.arm_path = path;
  const auto alpha_with = [&](const std::vector<msg::HumanFacts>& humans, std::string_view task_human = "") {
    context.task_human = task_human;
    auto b = make_avoid(p.attention, &context);
    msg::SpatialFacts facts;
    facts.humans = humans;
    sense(*b, facts);
    return std::pair{b->state().alpha, b->state().period};
  };
  const auto [looking, looking_period] = alpha_with({person_at("far", 0.5, -1.2, 0.1)});
  expect_true(f, "a bystander who looks at the robot: alpha = p/p_max",
              std::abs(looking - looking_period / 10.0) < 1e-9);
  const auto [away, away_period] = alpha_with({person_at("far", 0.5, -1.2, 0.9)});
  const double share = away / (away_period / 10.0);
  expect_true(f, "a bystander 1.0 m from the path looking away slows the arm to 50-60 % (got " +
                     std::to_string(share) + ")",
              share >= 0.5 && share <= 0.6);
  expect_true(f, "... and never stops it", away > 0.0);
  expect_true(f, "a person 0.8 m from the arm's path who looks away stops it",
              alpha_with({person_at("near-path", 0.5, -1.0, 0.9)}).first == 0.0);
  expect_true(f, "the task's own human looking away stops it wherever they stand",
              alpha_with({person_at("far", 0.5, -1.2, 0.9)}, "far").first == 0.0);
  expect_true(f, "anyone in the proximity space looking away stops it",
              alpha_with({person_at("close", -0.3, 0.8, 0.9)}).first == 0.0);
  return f;
}

// The paper's rule (attention.avoid.stop_for_everyone, heed eval paper): the same
// bystander stops the arm.
Failures avoid_paper_rule_stops_for_everyone(const Params& p) {
  Failures f;
  AttentionParams paper = p.attention;
  paper.avoid.stop_for_everyone = true;
  const std::vector<msg::Vec3> path = {{0.5, -0.2, 0.1}};
  BehaviourContext context;
  context.arm_path = path;
  auto b = make_avoid(paper, &context);
  msg::SpatialFacts facts;
  facts.humans = {person_at("far", 0.5, -1.2, 0.9)};
  sense(*b, facts);
  expect_true(f, "with the paper's rule a bystander looking away stops the arm", b->state().alpha == 0.0);
  auto ours = make_avoid(p.attention, &context);
  sense(*ours, facts);
  expect_true(f, "heed's rule (the configured one) only slows it", ours->state().alpha > 0.0);
  return f;
}

// --- recovery ------------------------------------------------------------------------

msg::SpatialFacts table_with(double box_x) {
  msg::SpatialFacts facts;
  auto box = test::object("boxa", 0.4, 0.2);
  box.pose.position = {box_x, 0.0, 0.05};
  facts.objects = {box};
  return facts;
}

// Back-off: 1 s after the first failure, doubled after each further one, at most 16 s.
Failures recovery_backs_off_doubling(const Params& p) {
  Failures f;
  TaskRecovery r(p.executive);
  const auto facts = table_with(0.5);
  const auto waiting_at = [&](double t) {
    r.update(facts, t);
    return r.waiting(msg::ExecutiveState::Pick, "", "boxa");
  };
  r.failed(msg::ExecutiveState::Pick, "", "boxa", facts, 0.0);
  expect_true(f, "waits 0.95 s after the first failure", waiting_at(0.95));
  expect_true(f, "due 1.05 s after it", !waiting_at(1.05));
  expect_true(f, "still ranked below other work once due", r.deferred(msg::ExecutiveState::Pick, "", "boxa"));
  r.failed(msg::ExecutiveState::Pick, "", "boxa", facts, 10.0);
  expect_true(f, "waits 1.9 s after the second failure", waiting_at(11.9));
  expect_true(f, "due 2.1 s after it", !waiting_at(12.1));
  double t = 20.0;
  for (int i = 3; i <= 6; ++i, t += 100.0) r.failed(msg::ExecutiveState::Pick, "", "boxa", facts, t);
  t -= 100.0;  // the sixth failure: 1, 2, 4, 8, 16, then 16 s again
  expect_true(f, "the sixth failure waits the longest back-off, 15.9 s", waiting_at(t + 15.9));
  expect_true(f, "... and is due at 16.1 s: never given up", !waiting_at(t + 16.1));
  r.succeeded(msg::ExecutiveState::Pick, "", "boxa");
  expect_true(f, "a completed triple is forgotten", !r.deferred(msg::ExecutiveState::Pick, "", "boxa"));
  return f;
}

// A change in the scene ends the wait early (not before the first back-off): the
// object moved 5.5 cm (beyond the 5 cm threshold) but not one moved 4.5 cm.
Failures recovery_retries_after_a_change_in_the_scene(const Params& p) {
  Failures f;
  for (const double moved : {0.045, 0.055}) {
    TaskRecovery r(p.executive);
    r.failed(msg::ExecutiveState::Pick, "", "boxa", table_with(0.5), 0.0);
    r.failed(msg::ExecutiveState::Pick, "", "boxa", table_with(0.5), 0.0);  // the second: 2 s
    r.update(table_with(0.5 + moved), 1.5);
    const bool waiting = r.waiting(msg::ExecutiveState::Pick, "", "boxa");
    if (moved < 0.05) expect_true(f, "a 4.5 cm move is no change: still waiting at 1.5 s", waiting);
    else expect_true(f, "a 5.5 cm move is a change: due at 1.5 s", !waiting);
  }
  TaskRecovery r(p.executive);
  r.failed(msg::ExecutiveState::Pick, "", "boxa", table_with(0.5), 0.0);
  r.update(table_with(0.6), 0.5);
  expect_true(f, "a change before the first back-off has passed waits for it",
              r.waiting(msg::ExecutiveState::Pick, "", "boxa"));
  return f;
}

// Starts of PICK by the attention system (the executive's StartTask) while ticking it
// on `facts`; the tests report failures as the task layer would.
struct Driven {
  explicit Driven(const Params& p) : system(p.attention, p.executive) {}
  AttentionSystem system;
  msg::SpatialFacts facts;
  double t = 0.0;
  struct Start {
    double t;
    std::string object;
    int retry;
  };
  std::vector<Start> starts;
  bool run_until_start(double until) {
    while (t < until - 1e-9) {
      t += 0.01;
      system.tick(facts, static_cast<std::int64_t>(std::llround(t * 1e9)));
      const auto& e = system.executive();
      if (e.command == Command::StartTask) {
        starts.push_back({t, e.object, e.retry});
        return true;
      }
    }
    return false;
  }
  void fail(const std::string& object) { system.task_failed(msg::ExecutiveState::Pick, "", object, facts, t); }
};

msg::ObjectFacts box_at(std::string id, double y, double reach_cost) {
  auto o = test::object(std::move(id), 0.4, reach_cost);
  o.pose.position = {0.5, y, 0.05};
  return o;
}

// Two objects: PICK boxa fails; boxb is picked next, at once (the failed one ranks
// below other work, and waits).
Failures executive_picks_other_work_first(const Params& p) {
  Failures f;
  Driven d(p);
  d.facts.objects = {box_at("boxa", -0.2, 0.2), box_at("boxb", 0.2, 0.3)};
  if (!d.run_until_start(1.0)) return {"no PICK started"};
  expect_true(f, "boxa (more reachable) first", d.starts.back().object == "boxa");
  const double failed_at = d.t;
  d.fail("boxa");
  if (!d.run_until_start(d.t + 0.5)) return {"nothing started after boxa failed"};
  expect_true(f, "boxb next, a first try", d.starts.back().object == "boxb" && d.starts.back().retry == 0);
  expect_true(f, "boxb at once (within 0.2 s)", d.starts.back().t - failed_at < 0.2);
  return f;
}

// One object whose PICK keeps failing: tried again after 1, 2, 4, 8, 16, 16 s, each
// start saying how many failures came before; never given up while it is there.
Failures executive_retries_after_a_doubling_back_off(const Params& p) {
  Failures f;
  Driven d(p);
  d.facts.objects = {box_at("boxa", -0.2, 0.2)};
  if (!d.run_until_start(1.0)) return {"no PICK started"};
  for (int n = 1; n <= 6; ++n) {
    const double failed_at = d.t;
    d.fail("boxa");
    if (!d.run_until_start(d.t + 40.0)) return {"boxa not tried again after failure " + std::to_string(n)};
    const auto& s = d.starts.back();
    const double expected = std::min(16.0, std::pow(2.0, n - 1));
    const double waited = s.t - failed_at;
    expect_true(f, "failure " + std::to_string(n) + ": tried again after " + std::to_string(expected) + " s (waited " +
                       std::to_string(waited) + " s, retry " + std::to_string(s.retry) + ")",
                s.object == "boxa" && s.retry == n && waited >= expected - 1e-6 && waited < expected + 0.15);
  }
  return f;
}

struct Scenario {
  const char* name;
  Failures (*run)(const Params&);
};
const Scenario kScenarios[] = {
    {"pick_keeps_its_object", pick_keeps_its_object},
    {"place_keeps_its_target", place_keeps_its_target},
    {"give_keeps_its_hand", give_keeps_its_hand},
    {"avoid_stops_only_for_people_the_arm_could_meet", avoid_stops_only_for_people_the_arm_could_meet},
    {"avoid_paper_rule_stops_for_everyone", avoid_paper_rule_stops_for_everyone},
    {"recovery_backs_off_doubling", recovery_backs_off_doubling},
    {"recovery_retries_after_a_change_in_the_scene", recovery_retries_after_a_change_in_the_scene},
    {"executive_picks_other_work_first", executive_picks_other_work_first},
    {"executive_retries_after_a_doubling_back_off", executive_retries_after_a_doubling_back_off},
};

class Behaves : public ::testing::TestWithParam<Scenario> {};

TEST_P(Behaves, AsSpecifiedWithTheDefaults) {
  const Failures f = GetParam().run(defaults());
  EXPECT_TRUE(f.empty()) << GetParam().name << ":" << describe(f);
}

INSTANTIATE_TEST_SUITE_P(Scenarios, Behaves, ::testing::ValuesIn(kScenarios),
                         [](const auto& case_info) { return std::string(case_info.param.name); });

// --- sensitivity ---------------------------------------------------------------------

struct Shift {
  const char* key;
  std::function<void(Params&, double)> scale;  // factor 0.8 or 1.2
};

std::vector<Shift> shifts() {
  return {
      {"attention.pick.target_margin", [](Params& p, double k) { p.attention.pick.target_margin *= k; }},
      {"attention.place.target_margin", [](Params& p, double k) { p.attention.place.target_margin *= k; }},
      {"attention.give.hand_margin", [](Params& p, double k) { p.attention.give.hand_margin *= k; }},
      {"executive.n_confirm",
       [](Params& p, double k) {
         const int step = std::max(1, static_cast<int>(std::lround(p.executive.n_confirm * std::abs(k - 1))));
         p.executive.n_confirm += k > 1 ? step : -step;
         p.attention.target_confirm = p.executive.n_confirm;  // one key, both read it
       }},
      {"attention.avoid.path_reach_m", [](Params& p, double k) { p.attention.avoid.path_reach_m *= k; }},
      {"attention.avoid.bystander_slowdown", [](Params& p, double k) { p.attention.avoid.bystander_slowdown *= k; }},
      {"attention.avoid.stop_for_everyone",
       [](Params& p, double) { p.attention.avoid.stop_for_everyone = !p.attention.avoid.stop_for_everyone; }},
      {"executive.recovery.backoff_s", [](Params& p, double k) { p.executive.backoff_s *= k; }},
      {"executive.recovery.backoff_max_s", [](Params& p, double k) { p.executive.backoff_max_s *= k; }},
      {"executive.recovery.scene_change_m", [](Params& p, double k) { p.executive.scene_change_m *= k; }},
  };
}

class Shifted : public ::testing::TestWithParam<std::tuple<std::size_t, double>> {};

TEST_P(Shifted, IsNoticedBySomeScenario) {
  const auto [index, factor] = GetParam();
  const Shift shift = shifts()[index];
  ASSERT_NE(config::find_spec(shift.key), nullptr) << shift.key << " is not registered";
  Params p = defaults();
  shift.scale(p, factor);
  std::string noticed;
  for (const auto& s : kScenarios)
    if (!s.run(p).empty()) {
      noticed = s.name;
      break;
    }
  EXPECT_FALSE(noticed.empty()) << shift.key << " times " << factor << " changes no asserted behaviour";
}

INSTANTIATE_TEST_SUITE_P(Parameters, Shifted,
                         ::testing::Combine(::testing::Range<std::size_t>(0, shifts().size()),
                                            ::testing::Values(0.8, 1.2)),
                         [](const auto& case_info) {
                           std::string name = shifts()[std::get<0>(case_info.param)].key;
                           for (auto& c : name)
                             if (c == '.') c = '_';
                           return name + (std::get<1>(case_info.param) < 1 ? "_minus20" : "_plus20");
                         });

}  // namespace
}  // namespace heed::controller
