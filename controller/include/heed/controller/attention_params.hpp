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

#include "heed/core/status.hpp"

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
  double proximity_max_m = 1.0;        // spaces.proximity_max_m: AVOID's visibility stop for anyone inside
  // executive.n_confirm: a behaviour's target gives way to a better one only on this
  // many sensings in a row (target commitment, behaviours/common.hpp), as a task does.
  int target_confirm = 3;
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
    // Several people (SPEC §3): Eq. 13's visibility stop is for the people the arm
    // could meet (behaviours/avoid.cpp).
    double path_reach_m = 0.9;         // attention.avoid.path_reach_m: pelvis to the arm's remaining path
    double bystander_slowdown = 0.5;   // attention.avoid.bystander_slowdown: α × (1 − this × c_visib)
    bool stop_for_everyone = false;    // attention.avoid.stop_for_everyone: the paper's rule
  } avoid;

  struct Pick {
    double dmax_m = 0.7;               // attention.pick.dmax_m
    double range_m = 3.0;              // attention.pick.range_m
    double target_margin = 0.1;        // attention.pick.target_margin: reach cost, target commitment
  } pick;

  struct Place {
    double dmax_m = 0.7;               // attention.place.dmax_m
    double target_margin = 0.1;        // attention.place.target_margin: reach cost, target commitment
  } place;

  HandoverParams give;
  HandoverParams receive;

  // Reads every field from `config` (throws config::ConfigError only if a key is not
  // registered, which is a programming error).
  static AttentionParams from_config(const config::Config& config);
  // The relations between fields; the message names the key, its value and the rule.
  Status validate() const;
};

struct ExecutiveParams {
  int k_new_old = 3;  // executive.k_new_old: p_old − p_new must exceed this to switch
  int n_confirm = 3;  // executive.n_confirm: consecutive evaluations that must agree
  // Recovery (task_recovery.hpp): a failed task waits, ranked below other work.
  double backoff_s = 1.0;       // executive.recovery.backoff_s: the first wait, doubled per failure
  double backoff_max_s = 16.0;  // executive.recovery.backoff_max_s: the longest wait
  double scene_change_m = 0.05; // executive.recovery.scene_change_m: a move that ends the wait early

  static ExecutiveParams from_config(const config::Config& config);
  Status validate() const;
};

}  // namespace heed::controller
