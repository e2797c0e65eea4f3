// Reading and checking the attentional system's and executive's parameters.
#include "heed/controller/attention_params.hpp"

#include <cstdio>

#include "heed/core/config.hpp"

namespace heed::controller {
namespace {

std::string num(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", v);
  return buffer;
}

HandoverParams handover(const config::Config& c, const char* name) {
  const std::string prefix = std::string("attention.") + name;
  HandoverParams p;
  p.range_m = c.number("attention.give.range_m");
  p.beta = c.number(prefix + ".beta");
  p.gamma = c.number(prefix + ".gamma");
  p.dmax_m = c.number(prefix + ".dmax_m");
  p.hand_margin = c.number(prefix + ".hand_margin");
  return p;
}

}  // namespace

AttentionParams AttentionParams::from_config(const config::Config& c) {
  AttentionParams p;
  p.periods.min = c.integer("attention.period_min");
  p.periods.max = c.integer("attention.period_max");
  p.tick_s = c.number("clock.attention_tick_s");
  p.fixed_rate = c.boolean("attention.fixed_rate");
  p.visibility_threshold = c.number("costmap.visibility.threshold");
  p.reach_threshold = c.number("costmap.reach.threshold");
  p.contact_m = c.number("spaces.contact_m");
  p.interaction_max_m = c.number("spaces.interaction_max_m");
  p.proximity_max_m = c.number("spaces.proximity_max_m");
  p.target_confirm = c.integer("executive.n_confirm");
  p.human_v_max = c.number("human.v_max");
  p.search_period = c.integer("attention.search.period");
  p.track = {c.number("attention.track.range_m"), c.number("attention.track.beta"),
             c.number("attention.track.gamma"), c.number("attention.track.delta")};
  p.avoid = {c.number("attention.avoid.beta"),         c.number("attention.avoid.gamma"),
             c.number("attention.avoid.delta"),        c.number("attention.avoid.lambda"),
             c.number("attention.avoid.path_reach_m"), c.number("attention.avoid.bystander_slowdown"),
             c.boolean("attention.avoid.stop_for_everyone")};
  p.pick = {c.number("attention.pick.dmax_m"), c.number("attention.pick.range_m"),
            c.number("attention.pick.target_margin")};
  p.place = {c.number("attention.place.dmax_m"), c.number("attention.place.target_margin")};
  p.give = handover(c, "give");
  p.receive = handover(c, "receive");
  return p;
}

Status AttentionParams::validate() const {
  if (periods.min < 1)
    return Error{"attention.period_min = " + std::to_string(periods.min) + ": must be at least 1"};
  if (periods.max < periods.min)
    return Error{"attention.period_max = " + std::to_string(periods.max) + ": must be at least attention.period_min (" +
                 std::to_string(periods.min) + ")"};
  if (!(tick_s > 0)) return Error{"clock.attention_tick_s = " + num(tick_s) + ": must be positive"};
  if (target_confirm < 1)
    return Error{"executive.n_confirm = " + std::to_string(target_confirm) + ": must be at least 1 (target commitment)"};
  if (avoid.bystander_slowdown < 0 || avoid.bystander_slowdown >= 1)
    return Error{"attention.avoid.bystander_slowdown = " + num(avoid.bystander_slowdown) + ": must be in [0, 1)"};
  if (contact_m >= interaction_max_m)
    return Error{"spaces.contact_m = " + num(contact_m) + ": must be below spaces.interaction_max_m (" +
                 num(interaction_max_m) + ")"};
  for (auto [key, d] : {std::pair{"attention.pick.dmax_m", pick.dmax_m}, std::pair{"attention.place.dmax_m", place.dmax_m},
                        std::pair{"attention.give.dmax_m", give.dmax_m},
                        std::pair{"attention.receive.dmax_m", receive.dmax_m}})
    if (!(d > 0)) return Error{std::string(key) + " = " + num(d) + ": must be positive"};
  for (auto [key, b] : {std::pair{"attention.give.beta", give.beta}, std::pair{"attention.receive.beta", receive.beta}})
    if (b < 0 || b > 1) return Error{std::string(key) + " = " + num(b) + ": must be in [0, 1]"};
  return {};
}

ExecutiveParams ExecutiveParams::from_config(const config::Config& c) {
  ExecutiveParams p;
  p.k_new_old = c.integer("executive.k_new_old");
  p.n_confirm = c.integer("executive.n_confirm");
  p.backoff_s = c.number("executive.recovery.backoff_s");
  p.backoff_max_s = c.number("executive.recovery.backoff_max_s");
  p.scene_change_m = c.number("executive.recovery.scene_change_m");
  return p;
}

Status ExecutiveParams::validate() const {
  if (k_new_old < 0) return Error{"executive.k_new_old = " + std::to_string(k_new_old) + ": must be at least 0"};
  if (n_confirm < 1) return Error{"executive.n_confirm = " + std::to_string(n_confirm) + ": must be at least 1"};
  if (!(backoff_s > 0)) return Error{"executive.recovery.backoff_s = " + num(backoff_s) + ": must be positive"};
  if (backoff_max_s < backoff_s)
    return Error{"executive.recovery.backoff_max_s = " + num(backoff_max_s) +
                 ": must be at least executive.recovery.backoff_s (" + num(backoff_s) + ")"};
  if (!(scene_change_m > 0)) return Error{"executive.recovery.scene_change_m = " + num(scene_change_m) + ": must be positive"};
  return {};
}

}  // namespace heed::controller
