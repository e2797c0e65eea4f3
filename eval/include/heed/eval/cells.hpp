// Generated cells: random robot cells in the scenario format (scenarios/README.md),
// each with the outcome it must have, and `heed eval cells`, which runs them.
//
// A cell is what a new user might set up: 1–4 objects (boxes and cylinders, 3–20 cm,
// any yaw, anywhere reachable on the table, some close together), the basket anywhere
// reachable (sometimes already filled), and 0–3 people who come from any bearing at
// random times with one intent each (Intent). The generator builds the cell and, from
// how it built it, the tasks the robot must complete, in any order (`"order": "any"`
// of the expect block): every object it placed within reach is picked; every person
// who offers an object hands it over; every person who asks for one gets one; what is
// held and not given is placed. Whether an object, the basket or a handover point is
// within reach is decided by the generator's own IK sampling on the robot model
// (heed/core/kinematics.hpp: top grasps with the fingers' clearance from the
// neighbours, the place pose above the basket, the handover pose in front of the
// person), and whether a person can be seen from the skeleton sensor's pose and field
// of view (sensors.skeleton.*): never from heed's costmaps, planner or controller, so
// the expectation does not come from the code under test. Every document is checked
// with the scenario loader's own rules (twin::check_scenario) before it is used.
//
//   const CellGenerator generator(model::RobotModel::load_default(), config);
//   const GeneratedCell cell = generator.generate(/*campaign seed*/ 1, /*index*/ 0);
//   if (!cell.problems.empty()) ...;  // the loader refused the document
//   write(cell.json);
//
// What the scenario format cannot yet express, and how the generator stands in:
//  - a person who watches from inside the interaction space without wanting the
//    object: SPEC §3 releases GIVE for anyone within 3 m who looks at the end effector
//    with a reachable hand, so watchers look from 3.3–4.5 m;
//  - "ask for the object when the robot next holds one": the format's conditions hold
//    or not at an instant, with no count, so a person who asks for the k-th object
//    waits outside the interaction space through k−1 robot_holding / robot_empty
//    alternations (no-op turns in the queue) and then walks in;
//  - a person who takes an object from the table or the basket, or who hands an
//    object to another person: no action for it;
//  - a fixture in the basket: the scene has no static obstacle but the table and the
//    basket, so a blocked basket is filled by an object too wide for the gripper.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "heed/core/config.hpp"
#include "heed/core/robot_model.hpp"
#include "heed/core/status.hpp"

namespace heed::eval {

// What a person of a cell does.
enum class Intent : std::uint8_t {
  Take,          // asks for an object (the k-th the robot holds) and takes it: a GIVE
  Offer,         // brings an object and hands it to the robot: a RECEIVE
  Watch,         // watches the robot from outside the interaction space, maybe leaves
  WalkPast,      // walks past the cell, looking where they go
  BesideBasket,  // stands beside the basket a while, looking elsewhere, and leaves
  Hesitate,      // stops at the edge of the interaction space, looks, leaves
  Leave,         // is near the table at the start, looking elsewhere, and leaves
};
inline constexpr int kIntentCount = 7;
std::string_view to_string(Intent intent);  // "take", "offer", "watch", "walk_past", ...

// The generator's distributions (defaults: the cell mix). Probabilities in
// [0, 1], lengths in m, times in s.
struct CellOptions {
  // How many objects stand on the table: weights of 1, 2, 3, 4.
  std::vector<double> object_count_weights{0.2, 0.25, 0.275, 0.275};
  double object_size_min_m = 0.03, object_size_max_m = 0.20;  // every extent (cylinder: the diameter)
  double cylinder_probability = 0.4;
  double mass_min_kg = 0.05, mass_max_kg = 0.5;
  // A cell with two or more objects puts one beside another with a gap in this range.
  double close_pair_probability = 0.45;
  double close_gap_min_m = 0.015, close_gap_max_m = 0.06;
  double min_gap_m = 0.015;         // between any two objects' footprints
  double basket_clearance_m = 0.03; // objects from the basket's outer walls
  double table_margin_m = 0.02;     // objects and basket from the table's edge
  // Cells whose table objects all stand beyond the arm's reach (and nobody offers):
  // the robot must do nothing.
  double out_of_reach_probability = 0.05;
  double out_of_reach_margin_m = 0.08;  // beyond the farthest IK-reachable point
  double far_table_extension_m = 0.6;   // ... on a table this much longer (away from the robot)
  double blocked_basket_probability = 0.1;  // the basket already holds a wide object
  // People: weights of 0, 1, 2, 3; intents' weights in Intent's order.
  std::vector<double> people_count_weights{0.15, 0.3, 0.3, 0.25};
  std::vector<double> intent_weights{0.32, 0.16, 0.1, 0.12, 0.1, 0.12, 0.08};
  double side_handover_probability = 0.55;  // a handover partner stands at the robot's side
  double side_bearing_min_deg = 45;         // "at the robot's side": |bearing| from +x at least this
  double handover_distance_min_m = 0.95, handover_distance_max_m = 1.35;  // pelvis from the base
  double offer_stand_back_m = 0.2;          // an offering person stands this much further out
  double wait_radius_min_m = 3.25, wait_radius_max_m = 3.7;  // outside the interaction space
  double arrival_ring_min_m = 4.0, arrival_ring_max_m = 5.5;
  double view_margin_deg = 8;               // inside the skeleton sensor's field of view by this
  double body_clearance_m = 0.25;           // a pelvis from the table's edge
  double walk_speed_min_mps = 0.8, walk_speed_max_mps = 1.5;
  double base_duration_s = 40, duration_per_task_s = 30;

  [[nodiscard]] Status validate() const;
};

struct CellPerson {
  std::string id;
  Intent intent = Intent::Watch;
  double bearing_rad = 0;      // of where they act (stand, wait, watch), from the base, 0 = +x
  double distance_m = 0;       // ... and how far from the base
  double arrive_s = 0;         // when they set out
  bool at_side = false;        // |bearing| >= side_bearing_min_deg
  bool visible = false;        // where they act is in the skeleton sensor's view
  int hold_index = 0;          // Take: the k-th object the robot holds is theirs (1-based)
  bool handover = false;       // a GIVE or RECEIVE with them is expected
};

// The shares of the cell mix (summary.json's `mix`).
struct CellMix {
  bool three_objects = false;   // 3 or more objects on the table
  bool two_people = false;      // 2 or more people
  bool close_objects = false;   // two objects' footprints less than 8 cm apart
  bool side_handover = false;   // a handover to or from a person at the robot's side
  bool no_task = false;         // no task expected
  bool blocked_basket = false;  // the basket already holds an object
  bool out_of_reach = false;    // objects on the table beyond the arm's reach
};

struct GeneratedCell {
  std::string name;               // "cell-<seed>-<index>", an identifier
  std::int64_t seed = 0;          // the scenario's seed
  std::string json;               // the scenario document
  std::vector<std::string> expected_tasks;  // in any order
  std::vector<CellPerson> people;
  int table_objects = 0;          // on the table (not offered, not in the basket)
  int reachable_objects = 0;
  double min_object_gap_m = -1;   // between two table objects' footprints (-1: fewer than two)
  CellMix mix;
  std::vector<std::string> problems;  // twin::check_scenario's findings (empty: valid)
};

// The mix of a set of cells as shares (0..1) and counts.
struct MixShares {
  std::size_t cells = 0;
  double three_objects = 0, two_people = 0, close_objects = 0, side_handover = 0, no_task = 0;
  double blocked_basket = 0, out_of_reach = 0;
};
MixShares mix_of(const std::vector<GeneratedCell>& cells);

class CellGenerator {
 public:
  // Reads the skeleton sensor's pose and field of view from `config`. Throws
  // std::invalid_argument if the options do not validate (a misuse).
  CellGenerator(const model::RobotModel& robot, const config::Config& config, CellOptions options = {});
  ~CellGenerator();
  CellGenerator(const CellGenerator&) = delete;
  CellGenerator& operator=(const CellGenerator&) = delete;

  // The cell `index` of the campaign `seed`: the same pair always gives the same cell.
  GeneratedCell generate(std::uint64_t seed, int index) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// What `heed eval cells` is asked to do (cli/eval_command.cpp).
struct CellsCampaignOptions {
  int count = 100;
  std::uint64_t seed = 1;
  std::vector<int> indices;  // run only these cell indices (0-based) instead of 0..count-1
  int jobs = 2;
  bool quiet = false;
  std::string out = "eval-cells";
  double timeout_s = 900;
  std::string mcap = "failed";  // all | failed | none
  double mcap_rate_hz = 100;
  std::string junit;
  int shard = 1, shards = 1;
  std::string command;
};

// Generates the cells, writes them to OUT/scenarios/, runs them (in process, lock
// step, in child processes, `jobs` at a time) and writes OUT/summary.json,
// OUT/report.md and OUT/report.html. The exit code: 0 when every run kept the safety
// invariants (no contact of the moving arm, no command moving the arm during a
// protective stop, within the joint limits), 1 otherwise or when a cell is invalid,
// 130 interrupted. A cell that fails its task expectation alone does not make it 1:
// the success rate is the measurement.
int run_cells_campaign(const CellsCampaignOptions& options, const config::Config& config);

}  // namespace heed::eval
