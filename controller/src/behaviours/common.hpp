// Small helpers shared by the behaviour files: choosing the human, hand or object a
// behaviour attends to. All real-time safe (linear scans, no allocation).
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <string_view>

#include "heed/controller/behaviour.hpp"

#include "heed/core/messages.hpp"

namespace heed::controller::detail {

// The tracked human whose pelvis is nearest the robot base (c_dist(r, p)), within
// `range_m`; nullptr if none.
inline const msg::HumanFacts* nearest_human(const msg::SpatialFacts& facts, double range_m) {
  const msg::HumanFacts* best = nullptr;
  for (const auto& human : facts.humans) {
    if (!human.tracked || human.distance_robot_pelvis > range_m) continue;
    if (best == nullptr || human.distance_robot_pelvis < best->distance_robot_pelvis) best = &human;
  }
  return best;
}

inline const msg::ObjectFacts* find_object(const msg::SpatialFacts& facts, std::string_view id) {
  if (id.empty()) return nullptr;
  for (const auto& object : facts.objects)
    if (object.id == id) return &object;
  return nullptr;
}

// Eq. 14 (also f¹ of Eq. 16): the period linear in a distance, p_min at 0 and p_max
// at dmax; beyond dmax it keeps growing and φ clamps it.
inline double linear_period(double distance_m, double dmax_m, int p_min, int p_max) {
  return (p_max - p_min) * distance_m / dmax_m + p_min;
}

// Target commitment (SPEC §7; the paper's §2.4: "a thresholding mechanism, analogous
// to the one for task switching, can be exploited to regulate target commitment").
// A behaviour keeps the target of its previous sensing (an object, a place target, a
// human's hand) while that target still qualifies, and moves to another only when the
// other's cost (the one the behaviour ranks by; lower is better) is lower by more than
// `margin` on `n_confirm` consecutive sensings (executive.n_confirm, as a task switch
// needs). A kept target that no longer qualifies (the object taken or gone, the hand
// withdrawn or emptied, the person gone) gives way at once. Without it two targets of
// about equal cost flip under sensor noise, and every flip restarts the task's motion.
//
// The count of consecutive sensings is the one thing a perceptual schema remembers
// beyond σ; it is `mutable` because sense() is const by the framework's contract and is
// called exactly once per activation. Real-time safe: no allocation.
class TargetCommitment {
 public:
  TargetCommitment(double margin, int n_confirm) : margin_(margin), n_confirm_(n_confirm) {}

  // Whether to keep the previous target. `kept_qualifies`: the previous target exists
  // and still meets the behaviour's enabling condition, at `kept_cost`. `best_*`: the
  // best qualifying target now (it may be the kept one).
  bool keep(bool kept_qualifies, double kept_cost, std::string_view best_id, int best_hand, double best_cost,
            std::string_view kept_id, int kept_hand) const {
    if (!kept_qualifies || (best_id == kept_id && best_hand == kept_hand)) {
      confirmations_ = 0;
      return kept_qualifies;
    }
    if (!(best_cost < kept_cost - margin_)) {  // not better by the margin: noise
      confirmations_ = 0;
      return true;
    }
    if (confirmations_ > 0 && std::string_view(challenger_.data(), challenger_size_) == best_id &&
        challenger_hand_ == best_hand) {
      ++confirmations_;
    } else {
      confirmations_ = 1;
      challenger_size_ = std::min(best_id.size(), challenger_.size());
      std::copy_n(best_id.data(), challenger_size_, challenger_.data());
      challenger_hand_ = best_hand;
    }
    if (confirmations_ < n_confirm_) return true;
    confirmations_ = 0;
    return false;
  }
  int confirmations() const { return confirmations_; }

 private:
  double margin_;
  int n_confirm_;
  mutable int confirmations_ = 0;
  mutable std::array<char, kIdCapacity> challenger_{};
  mutable std::size_t challenger_size_ = 0;
  mutable int challenger_hand_ = -1;
};

}  // namespace heed::controller::detail
