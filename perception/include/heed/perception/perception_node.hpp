// PerceptionNode: the perception process's logic (ARCHITECTURE.md), over any transport.
//
// Reads WorldTruth (the twin's ground truth) and JointState; runs the sensor models
// (sensors.hpp) on every Clock; publishes what they report as HumanSkeleton,
// ObjectPose and SafetyScan; keeps a track per human and object whose positions and
// velocities are estimated from those noisy reports (velocity_filter.hpp: never from
// the truth), and every perception update (perception.rate_hz) publishes SpatialFacts
// (facts.hpp), with the tracked positions predicted to the update's time. The sensor
// models are the only part that reads WorldTruth: a real cell has drivers in their
// place.
//
// The cell map: the fixtures (table, basket) are static cell geometry, known from
// the cell's configuration, not measured. Perception holds them and publishes them in
// SpatialFacts.fixtures (with their sizes: the planner's static scene) and, for the
// kinds that are not tables, as place targets. In simulation the cell's configuration
// is the scenario the twin loaded, so the map is taken from WorldTruth's fixtures
// (no sensor noise) whenever they change.
//
// People: a human whom the tracker has never measured is in no facts. One measured
// and then not reported for perception.track_timeout_s is published as not tracked,
// at the last measured pelvis, with the time of that measurement (last_seen_ns); an
// object likewise as not visible.
//
//   auto loaded = Costmaps::load(config, {});
//   PerceptionNode node(transport, config, std::move(loaded.costmaps), seed);
//   NodeRunner(transport, node, options).run();
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "heed/core/node.hpp"
#include "heed/core/transport.hpp"
#include "heed/perception/costmaps.hpp"
#include "heed/perception/facts.hpp"
#include "heed/perception/sensors.hpp"
#include "heed/perception/skeleton_gate.hpp"
#include "heed/perception/velocity_filter.hpp"

namespace heed::config { class Config; }

namespace heed::perception {

struct PerceptionNodeOptions {
  SkeletonTrackerOptions skeleton;
  ObjectLocaliserOptions objects;
  SafetyScannerOptions scanner;
  TrackFilterOptions filter;
  double rate_hz = 30.0;         // perception.rate_hz
  double track_timeout_s = 0.5;  // perception.track_timeout_s
  std::uint64_t seed = 1;        // sensors.seed
  static PerceptionNodeOptions from_config(const config::Config& config);
};

class PerceptionNode final : public Node {
 public:
  PerceptionNode(transport::Transport& transport, const PerceptionNodeOptions& options,
                 std::shared_ptr<const Costmaps> costmaps);

  std::string_view name() const override { return "perception"; }
  void on_clock(const msg::Clock& clock) override;

  std::int64_t updates() const { return updates_; }
  const SkeletonTracker& skeleton_tracker() const { return tracker_; }
  const ObjectLocaliser& object_localiser() const { return localiser_; }
  const SafetyScanner& safety_scanner() const { return scanner_; }

 private:
  struct HumanTrack {
    HumanView view;                 // last report, joints as measured
    std::int64_t last_seen_ns = 0;
    bool tracked = false;
    TrackFilter pelvis;
    std::array<TrackFilter, 2> hands;
  };
  struct ObjectTrack {
    ObjectView view;
    std::int64_t last_seen_ns = 0;
    TrackFilter position;
  };

  void on_skeleton(const msg::HumanSkeleton& skeleton);
  void on_object(const ObjectMeasurement& measurement);
  void update(std::int64_t now_ns);

  PerceptionNodeOptions options_;
  std::shared_ptr<const Costmaps> costmaps_;
  SkeletonTracker tracker_;
  ObjectLocaliser localiser_;
  SafetyScanner scanner_;
  FactsBuilder facts_builder_;
  transport::Writer<msg::HumanSkeleton> skeleton_writer_;
  transport::Writer<msg::ObjectPose> object_writer_;
  transport::Writer<msg::SpatialFacts> facts_writer_;
  transport::Writer<msg::SafetyScan> scan_writer_;
  transport::Reader<msg::WorldTruth> truth_reader_;
  transport::Reader<msg::JointState> joint_reader_;
  std::optional<msg::WorldTruth> truth_;
  bool truth_changed_ = false;
  std::optional<msg::JointState> joints_;
  std::map<std::string, HumanTrack> humans_;
  SkeletonGate skeleton_gate_{options_.filter};  // every joint, before the bodies are built
  msg::HumanSkeleton gated_;     // scratch
  std::map<std::string, ObjectTrack> objects_;
  std::vector<TargetView> targets_;
  std::vector<msg::FixtureFacts> fixtures_;  // the cell map
  std::int64_t period_ns_;
  std::int64_t next_update_ns_ = 0;
  std::int64_t updates_ = 0;
  // Scratch reused every update.
  std::vector<msg::HumanSkeleton> skeletons_;
  std::vector<ObjectMeasurement> measurements_;
  std::vector<msg::SafetyScan> scans_;
  std::vector<HumanView> human_views_;
  std::vector<ObjectView> object_views_;
  msg::SpatialFacts facts_;
};

}  // namespace heed::perception
