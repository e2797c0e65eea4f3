// The numbers of the attentional system and the executive (SPEC §3, §4, §6), read
// once from the configuration at start-up.
//
// Every field comes from a registered parameter (core/src/parameters.cpp, values in
// config/heed.json); the comment names the key. `from_config` copies them,
// `validate()` checks the relations between them that a per-key range cannot (p_min
// ≤ p_max, the contact distance inside the interaction space, ...) and names the key,
// the value and what is allowed. Neither is called inside the tick.
#pragma once

#include <optional>
#include <string>

namespace heed::config {
class Config;
}

namespace heed::controller {

// [p_min, p_max] of one behaviour's period, in ticks.
struct PeriodRange {
  int min = 1;   // attention.period_min
  int max = 10;  // attention.period_max
};

// Eq. 16–17 parameters of GIVE or RECEIVE.
struct HandoverParams {
  double range_m = 3.0;  // attention.give.range_m: pelvis distance within which it is released
  double beta = 0.7;     // attention.<give|receive>.beta: weight of the distance term f¹
  double gamma = 1.0;    // attention.<give|receive>.gamma: hand-speed normalisation, s/m
  double dmax_m = 2.0;   // attention.<give|receive>.dmax_m: f¹ reaches p_max at this distance
  // attention.<give|receive>.hand_margin: target-hand hysteresis (behaviours/
  // handover.hpp): another hand must be this much more reachable (reach cost, [0, 1])
  // to become the target.
  double hand_margin = 0.1;
};

struct AttentionParams {
  PeriodRange periods;
  double tick_s = 0.01;                // clock.attention_tick_s
  bool fixed_rate = false;             // attention.fixed_rate (baseline)
  double visibility_threshold = 0.5;   // costmap.visibility.threshold (K_visibility)
  double reach_threshold = 0.5;        // costmap.reach.threshold (K_reachability)
  double contact_m = 0.1;              // spaces.contact_m: AVOID stops at or below it
  double interaction_max_m = 3.0;      // spaces.interaction_max_m: AVOID's outer edge
  double human_v_max = 3.0;            // human.v_max (documentation of δ, γ; not used in f)

  int search_period = 10;              // attention.search.period (p_sr)

  struct Track {
    double range_m = 5.0;              // attention.track.range_m
    double beta = 1.8;                 // ticks/m
    double gamma = 3.0;                // ticks/(m/s), signed radial speed
    double delta = 1.0;                // ticks
  } track;

  struct Avoid {
    double beta = 1.8;                 // ticks/m of pelvis distance σ1
    double gamma = 1.2;                // ticks/m of body–robot distance σ2
    double delta = 3.0;                // ticks/(m/s) of radial speed of σ1
    double lambda = 1.0;               // ticks
  } avoid;

  struct Pick {
    double dmax_m = 0.7;               // attention.pick.dmax_m
    double range_m = 3.0;              // attention.pick.range_m
  } pick;

  struct Place {
    double dmax_m = 0.7;               // attention.place.dmax_m
  } place;

  HandoverParams give;
  HandoverParams receive;

  // Reads every field from `config` (throws config::ConfigError only if a key is not
  // registered, which is a programming error).
  static AttentionParams from_config(const config::Config& config);
  // The relations between fields; the message names the key, its value and the rule.
  [[nodiscard]] std::optional<std::string> validate() const;
};

struct ExecutiveParams {
  int k_new_old = 3;  // executive.k_new_old: p_old − p_new must exceed this to switch
  int n_confirm = 3;  // executive.n_confirm: consecutive evaluations that must agree

  static ExecutiveParams from_config(const config::Config& config);
  [[nodiscard]] std::optional<std::string> validate() const;
};

}  // namespace heed::controller
