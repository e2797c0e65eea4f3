// Simulated participants for the paper's second experiment (§3.2.2): seeded,
// stochastic human behaviour models that write scenario documents.
//
// The paper had five subjects, four trials each per interaction phase (pick, give,
// place, receive), who were "not informed about the robot behaviour". Here each
// subject is a Participant: a set of habits (walking speed and path, where they stop,
// how often they look at the robot or away and for how long, whether they hesitate,
// abrupt hand movements, how patient they are, how late they let go). A trial draws
// one concrete timeline from those habits with its own seed and writes it as a
// scenario (the twin's format, scenarios/README.md), so any trial of a campaign can
// be replayed with `heed run FILE.json --inproc`.
//
//   const auto people = twin::paper_participants();
//   auto doc = twin::participant_scenario(people[2], twin::TrialPhase::Give, 1, 42);
//   if (!doc.ok()) ...;             // the generated document failed validation
//   write(doc.json); run(*doc.scenario.scenario);
//
// What each phase's trial is (the robot cannot start a run holding an object, so
// place and give start with a pick; the phase measured is the named one):
//   pick    the object is on the table; the participant walks into the cell,
//           watches, glances, fidgets, leaves. Expected tasks: pick.
//   place   as pick, the participant a bystander who mostly looks elsewhere (a person
//           looking at the robot within reach would be a GIVE candidate).
//           Expected: pick, place.
//   give    the participant comes to the table and asks for the object (take).
//           Expected: pick, give.
//   receive the participant brings the object and offers it. Expected: receive.
// The same (participant, phase, trial, seed) always gives the same document.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "heed/twin/scenario.hpp"

namespace heed::twin {

enum class TrialPhase : std::uint8_t { Pick = 0, Give = 1, Place = 2, Receive = 3 };
inline constexpr std::array<TrialPhase, 4> kTrialPhases{TrialPhase::Pick, TrialPhase::Give, TrialPhase::Place,
                                                        TrialPhase::Receive};
std::string_view to_string(TrialPhase phase);  // "pick", "give", "place", "receive"

// A participant's habits. Times in s, distances in m, speeds in m/s, rates per minute.
struct Habits {
  double walk_speed = 1.0;          // mean walking speed
  double walk_speed_spread = 0.1;   // standard deviation
  double approach_angle_deg = 40;   // start bearing drawn in ±this about +x
  double path_detour_m = 0.0;       // lateral via-point offset (0: straight)
  double stand_distance = 1.05;     // pelvis distance from the base at a handover
  double watch_distance = 1.8;      // where a bystander stops to watch
  double hesitation_probability = 0.0;  // stops on the way in
  double hesitation_s = 0.0;        // for about this long
  double attention = 0.8;           // share of the time spent looking at the robot
  double glance_away_rate = 2.0;    // look-away episodes per minute
  double glance_away_s = 0.8;       // mean episode length
  double abrupt_rate = 0.0;         // abrupt hand movements toward the robot per minute
  double reaction_s = 0.5;          // delay from arriving to offering / asking
  double let_go_after_s = 0.5;      // offer: letting go after the gripper closed
  double patience_s = 40.0;         // how long they wait at a handover before giving up
  double stay_s = 12.0;             // how long a bystander stays
};

struct Participant {
  std::string id;           // "p1" ... "p5", used in scenario names and as the human id
  std::string description;  // one line: the habits in words
  Habits habits;
};

// The five participants of the campaign, with distinct habits: brisk and direct,
// hesitant, distracted, fidgety (abrupt hands, stands close), cautious (slow, from
// the side, keeps its distance, lets go late).
const std::vector<Participant>& paper_participants();

struct [[nodiscard]] ParticipantScenario {
  std::string name;        // "<participant>-<phase>-t<trial>", an identifier
  std::string json;        // the scenario document
  ScenarioResult scenario = Error{"not parsed yet"};  // the document parsed and validated
  std::vector<std::string> expected_tasks;
  bool ok() const { return scenario.ok(); }
};

// One trial's scenario. `trial` counts from 1; `seed` is the campaign's seed: the
// document depends on (participant.id, phase, trial, seed) only. The scenario's own
// `seed` (sensor noise, planner) is derived from the same four.
ParticipantScenario participant_scenario(const Participant& participant, TrialPhase phase, int trial,
                                         std::uint64_t seed);

// The seed a trial uses (also written into its document).
std::uint64_t trial_seed(std::string_view participant_id, TrialPhase phase, int trial, std::uint64_t seed);

}  // namespace heed::twin
