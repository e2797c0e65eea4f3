// RECEIVE (SPEC §3): take the object a human offers. Shared model and its decisions:
// behaviours/handover.hpp (Eq. 16–18, with RECEIVE's own parameters).
//   Enabled while a reachable hand of a human within range holds an object, whatever
//   the gripper holds: the executive reads "enabled but the gripper is full" as an
//   offer it must place first for (SPEC §4). Released only when the gripper is empty.
//   The target object is the offered one; σ5 = its d_go (the hand–EE distance if
//   perception does not list it).
#include "behaviours/handover.hpp"
#include "heed/controller/behaviours.hpp"

namespace heed::controller {
namespace {

class Receive final : public Behaviour {
 public:
  Receive(const AttentionParams& params, const BehaviourContext* context)
      : Behaviour(msg::BehaviourId::Receive, params.periods, params.tick_s),
        model_(params.receive, params, msg::ExecutiveState::Receive, context) {}

 protected:
  Sensing sense(const msg::SpatialFacts& facts, bool holding) const override {
    const msg::HandFacts* hand = nullptr;
    Sensing s = model_.sense_hand(facts, detail::HandWanted::Holding, state().target_human, state().target_hand, "",
                                  &hand);
    if (hand == nullptr) return s;
    s.object = hand->holding;
    const auto* offered = detail::find_object(facts, hand->holding);
    s.sigma[4] = offered != nullptr ? offered->distance_to_gripper : hand->distance_to_ee;  // σ[5] = d_go
    s.gripper_ready = !holding;
    return s;
  }
  double monitor(const Sensing& now, const History& history) const override { return model_.monitor(now, history); }
  bool release(const Sensing& now, bool was_released) const override { return model_.release(now, was_released); }
  double motor(const Sensing& now, int period) const override { return model_.motor(now, period); }

 private:
  detail::HandoverModel model_;
};

}  // namespace

std::unique_ptr<Behaviour> make_receive(const AttentionParams& params, const BehaviourContext* context) {
  return std::make_unique<Receive>(params, context);
}

}  // namespace heed::controller
