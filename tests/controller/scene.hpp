// Builders for scripted spatial facts (no physics): the controller tests' fixtures.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "heed/controller/attention_params.hpp"
#include "heed/controller/behaviour.hpp"
#include "heed/core/config.hpp"
#include "heed/core/messages.hpp"

namespace heed::test {

inline msg::HandFacts hand(double reach_cost, double distance_to_ee, std::string holding = "") {
  msg::HandFacts h;
  h.reach_cost = reach_cost;
  h.distance_to_ee = distance_to_ee;
  h.holding = std::move(holding);
  return h;
}

// A tracked human whose pelvis is `pelvis_m` from the base; body–robot distance
// defaults to pelvis − 0.3 m (at least 0); looking at the robot unless told.
inline msg::HumanFacts human(std::string id, double pelvis_m, double visibility = 0.1, double body_m = -1.0) {
  msg::HumanFacts h;
  h.id = std::move(id);
  h.tracked = true;
  h.pelvis = {pelvis_m, 0, 0};
  h.distance_robot_pelvis = pelvis_m;
  h.distance_human_robot = body_m >= 0 ? body_m : std::max(0.0, pelvis_m - 0.3);
  h.visibility_of_robot = visibility;
  h.hands = {hand(0.9, 2.0), hand(0.9, 2.0)};  // unreachable unless told
  return h;
}

inline msg::ObjectFacts object(std::string id, double d_go, double reach_cost, std::string holder = "") {
  msg::ObjectFacts o;
  o.id = std::move(id);
  o.visible = true;
  o.distance_to_gripper = d_go;
  o.robot_reach_cost = reach_cost;
  o.holder = std::move(holder);
  return o;
}

inline msg::TargetFacts target(std::string id, double d_gt, double reach_cost) {
  msg::TargetFacts t;
  t.id = std::move(id);
  t.distance_to_gripper = d_gt;
  t.robot_reach_cost = reach_cost;
  return t;
}

inline msg::SpatialFacts holding(msg::SpatialFacts facts, std::string object_id) {
  facts.gripper = msg::GripperState::Holding;
  facts.held_object = std::move(object_id);
  return facts;
}

// The project's parameter file (tests run with HEED_ROOT set to the source tree).
inline const config::Config& project_config() {
  static const config::Config config = config::Config::load_default();
  return config;
}
inline controller::AttentionParams project_params() {
  return controller::AttentionParams::from_config(project_config());
}

struct Activation {
  std::int64_t tick;  // 1-based
  int period;         // p_b after the activation
  bool released;
  double alpha;
};

// Ticks `behaviour` once per element of `scene` (scene(t) gives the facts of tick t,
// 1-based) and returns what every activation produced.
inline std::vector<Activation> run(controller::Behaviour& behaviour, std::int64_t ticks,
                                   const std::function<msg::SpatialFacts(std::int64_t)>& scene,
                                   bool fixed_rate = false) {
  std::vector<Activation> out;
  for (std::int64_t t = 1; t <= ticks; ++t) {
    if (behaviour.tick(scene(t), fixed_rate)) {
      const auto& s = behaviour.state();
      out.push_back({t, s.period, s.released, s.alpha});
    }
  }
  return out;
}

}  // namespace heed::test
