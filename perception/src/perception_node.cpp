#include "heed/perception/perception_node.hpp"

#include <cmath>

#include "heed/core/config.hpp"

namespace heed::perception {

PerceptionNodeOptions PerceptionNodeOptions::from_config(const config::Config& c) {
  PerceptionNodeOptions o;
  o.skeleton = SkeletonTrackerOptions::from_config(c);
  o.objects = ObjectLocaliserOptions::from_config(c);
  o.scanner = SafetyScannerOptions::from_config(c);
  o.filter = TrackFilterOptions::from_config(c);
  o.rate_hz = c.number("perception.rate_hz");
  o.track_timeout_s = c.number("perception.track_timeout_s");
  o.seed = static_cast<std::uint64_t>(c.integer("sensors.seed"));
  return o;
}

PerceptionNode::PerceptionNode(transport::Transport& transport, const PerceptionNodeOptions& options,
                               std::shared_ptr<const Costmaps> costmaps)
    : options_(options),
      costmaps_(std::move(costmaps)),
      tracker_(options.skeleton, options.seed),
      localiser_(options.objects, options.seed),
      scanner_(options.scanner, options.seed),
      facts_builder_(*costmaps_),
      skeleton_writer_(transport.writer<msg::HumanSkeleton>()),
      object_writer_(transport.writer<msg::ObjectPose>()),
      facts_writer_(transport.writer<msg::SpatialFacts>()),
      scan_writer_(transport.writer<msg::SafetyScan>()),
      truth_reader_(transport.reader<msg::WorldTruth>([this](const msg::WorldTruth& w) {
        truth_ = w;
        truth_changed_ = true;
      })),
      joint_reader_(transport.reader<msg::JointState>([this](const msg::JointState& j) { joints_ = j; })),
      period_ns_(static_cast<std::int64_t>(std::llround(1e9 / options.rate_hz))) {}

void PerceptionNode::on_skeleton(const msg::HumanSkeleton& skeleton) {
  // A human never measured is unknown to perception: no track, in no facts.
  if (!skeleton.tracked && !humans_.contains(skeleton.id)) return;
  auto [it, inserted] = humans_.try_emplace(skeleton.id);
  HumanTrack& track = it->second;
  if (inserted) {
    track.pelvis = TrackFilter(options_.filter);
    track.hands = {TrackFilter(options_.filter), TrackFilter(options_.filter)};
  }
  if (!skeleton.tracked) {
    gated_ = skeleton;
    skeleton_gate_.apply(gated_);  // forgets the joints
    // The tracker lost this human (out of view or range): forget the motion.
    track.tracked = false;
    track.view.tracked = false;
    track.pelvis.reset();
    track.hands[0].reset();
    track.hands[1].reset();
    return;
  }
  const double t = static_cast<double>(skeleton.stamp_ns) * 1e-9;
  gated_ = skeleton;
  skeleton_gate_.apply(gated_);
  view_from_skeleton(gated_, track.view);
  (void)track.pelvis.update(track.view.pelvis, t);
  (void)track.hands[0].update(track.view.hands[0], t);
  (void)track.hands[1].update(track.view.hands[1], t);
  track.tracked = true;
  track.last_seen_ns = skeleton.stamp_ns;
}

void PerceptionNode::on_object(const ObjectMeasurement& m) {
  auto [it, inserted] = objects_.try_emplace(m.pose.id);
  ObjectTrack& track = it->second;
  if (inserted) {
    // Objects are carried by people and the robot: up to their speed, and the
    // marker noise is small, so a tighter gate than for skeletons would also do.
    track.position = TrackFilter(options_.filter);
  }
  track.view.id = m.pose.id;
  track.view.visible = m.pose.visible;
  track.view.pose = m.pose.pose;
  track.view.shape = m.shape;
  track.view.size = geometry::to_eigen(m.size);
  track.view.holder = m.holder;
  (void)track.position.update(geometry::to_eigen(m.pose.pose.position), static_cast<double>(m.pose.stamp_ns) * 1e-9);
  track.last_seen_ns = m.pose.stamp_ns;
}

void PerceptionNode::on_clock(const msg::Clock& clock) {
  const std::int64_t now = clock.stamp_ns;
  const msg::WorldTruth* truth = truth_ ? &*truth_ : nullptr;
  skeletons_.clear();
  tracker_.step(truth, now, skeletons_);
  for (const msg::HumanSkeleton& s : skeletons_) {
    skeleton_writer_.publish(s);
    on_skeleton(s);
  }
  measurements_.clear();
  localiser_.step(truth, now, measurements_);
  for (const ObjectMeasurement& m : measurements_) {
    object_writer_.publish(m.pose);
    on_object(m);
  }
  scans_.clear();
  scanner_.step(truth, now, scans_);
  for (const msg::SafetyScan& s : scans_) scan_writer_.publish(s);
  if (truth && truth_changed_) {
    // The cell map (see perception_node.hpp): the simulated cell's configuration.
    truth_changed_ = false;
    targets_.clear();
    fixtures_.clear();
    for (const msg::FixtureTruth& f : truth->fixtures) {
      fixtures_.push_back(msg::FixtureFacts{f.id, f.kind, f.pose, f.size});
      if (f.kind != "table") targets_.push_back(target_from_fixture(fixtures_.back()));
    }
  }
  if (now - next_update_ns_ > 4 * period_ns_) next_update_ns_ = now;
  if (now >= next_update_ns_) {
    next_update_ns_ += period_ns_;
    update(now);
  }
}

void PerceptionNode::update(std::int64_t now_ns) {
  const double now = static_cast<double>(now_ns) * 1e-9;
  const std::int64_t timeout_ns = static_cast<std::int64_t>(options_.track_timeout_s * 1e9);
  human_views_.clear();
  for (auto& [id, track] : humans_) {
    HumanView v = track.view;
    v.id = id;
    v.last_seen_ns = track.last_seen_ns;
    const bool fresh = track.tracked && now_ns - track.last_seen_ns <= timeout_ns;
    v.tracked = fresh;
    if (fresh && track.pelvis.initialised()) {
      // Predict the measured body to now (the tracker's latency) with the pelvis motion.
      const Eigen::Vector3d pelvis = track.pelvis.predict(now);
      const Eigen::Vector3d shift = pelvis - track.view.pelvis;
      v.pelvis = pelvis;
      v.pelvis_velocity = track.pelvis.velocity();
      v.head += shift;
      v.eyes += shift;
      v.feet += shift;
      for (auto& c : v.body) {
        c.a += shift;
        c.b += shift;
      }
      for (int s = 0; s < 2; ++s) {
        const auto i = static_cast<std::size_t>(s);
        v.shoulders[i].shoulder += shift;
        if (track.hands[i].initialised()) {
          v.hands[i] = track.hands[i].predict(now);
          v.hand_velocity[i] = track.hands[i].velocity();
        }
      }
    } else {
      v.pelvis_velocity.setZero();
      v.hand_velocity = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
      if (!fresh) v.body.clear();  // nothing to measure a distance to
    }
    human_views_.push_back(std::move(v));
  }
  object_views_.clear();
  for (auto& [id, track] : objects_) {
    ObjectView v = track.view;
    v.visible = now_ns - track.last_seen_ns <= timeout_ns;
    if (v.visible && track.position.initialised()) {
      v.pose.position = geometry::to_msg(track.position.predict(now));
      v.velocity = track.position.velocity();
    } else {
      v.velocity.setZero();
    }
    object_views_.push_back(std::move(v));
  }
  RobotView robot;
  if (joints_) {
    robot.q = geometry::to_eigen(joints_->position);
    robot.velocity = geometry::to_eigen(joints_->velocity);
    robot.gripper_opening = joints_->gripper_opening;
    robot.holding = joints_->gripper_holding;
    robot.held_object = joints_->held_object;
  } else {
    robot.q = costmaps_->kinematics().rest_posture();
  }
  facts_builder_.build(now_ns, robot, human_views_, object_views_, targets_, facts_);
  facts_.fixtures = fixtures_;
  facts_writer_.publish(facts_);
  ++updates_;
}

}  // namespace heed::perception
