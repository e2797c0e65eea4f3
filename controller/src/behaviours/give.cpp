// GIVE (SPEC §3): hand the held object to a human. Shared model and its decisions:
// behaviours/handover.hpp (Eq. 16–18).
//   Enabled while the gripper holds an object and a reachable empty hand of a human
//   within range exists; the target object is the held one, σ5 = its d_go.
#include "behaviours/handover.hpp"
#include "heed/controller/behaviours.hpp"

namespace heed::controller {
namespace {

class Give final : public Behaviour {
 public:
  Give(const AttentionParams& params, const BehaviourContext* context)
      : Behaviour(msg::BehaviourId::Give, params.periods, params.tick_s),
        model_(params.give, params, msg::ExecutiveState::Give, context) {}

 protected:
  Sensing sense(const msg::SpatialFacts& facts, bool holding) const override {
    if (!holding) return Sensing{};
    Sensing s = model_.sense_hand(facts, detail::HandWanted::Empty, state().target_human, state().target_hand,
                                  facts.held_object);
    s.object = facts.held_object;
    const auto* held = detail::find_object(facts, facts.held_object);
    s.sigma[4] = held != nullptr ? held->distance_to_gripper : 0.0;  // σ[5] = d_go
    return s;
  }
  double monitor(const Sensing& now, const History& history) const override { return model_.monitor(now, history); }
  bool release(const Sensing& now, bool was_released) const override { return model_.release(now, was_released); }
  double motor(const Sensing& now, int period) const override { return model_.motor(now, period); }

 private:
  detail::HandoverModel model_;
};

}  // namespace

std::unique_ptr<Behaviour> make_give(const AttentionParams& params, const BehaviourContext* context) {
  return std::make_unique<Give>(params, context);
}

}  // namespace heed::controller
