// FailsafeMonitor (failsafe_monitor.hpp).
#include "heed/controller/failsafe_monitor.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "heed/core/config.hpp"

namespace heed::controller {

std::string_view to_string(Watched w) {
  switch (w) {
    case Watched::Perception: return "perception";
    case Watched::Twin: return "twin";
    case Watched::Planner: return "planner";
  }
  return "?";
}

FailsafeParameters FailsafeParameters::from_config(const config::Config& c) {
  FailsafeParameters p;
  p.enabled = c.boolean("failsafe.enabled");
  p.input_deadline_s = c.number("safety.ssm.reaction_time_s") - c.number("clock.physics_step_s");
  p.liveliness_grace_s = c.number("failsafe.liveliness_grace_s");
  p.heartbeat_timeout_s = c.number("failsafe.heartbeat_timeout_s");
  p.degraded_loss_fraction = c.number("failsafe.degraded_loss_fraction");
  p.physics_step_s = c.number("clock.physics_step_s");
  const double facts_period_s = 1.0 / c.number("perception.rate_hz");
  if (p.enabled && p.input_deadline_s <= facts_period_s) {
    char text[320];
    std::snprintf(text, sizeof text,
                  "safety.ssm.reaction_time_s = %g s leaves the fail-safe an input deadline of %g s (less one "
                  "physics step), not longer than one SpatialFacts period (1 / perception.rate_hz = %g s): a silent "
                  "perception could not be noticed within the reaction time",
                  c.number("safety.ssm.reaction_time_s"), p.input_deadline_s, facts_period_s);
    throw config::ConfigError(text);
  }
  return p;
}

namespace {
double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
std::string seconds(double s) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.2f s", s);
  return buffer;
}
std::string milliseconds(double s) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.0f ms", s * 1e3);
  return buffer;
}
}  // namespace

FailsafeMonitor::FailsafeMonitor(transport::Transport& transport, FailsafeParameters parameters, MonotonicClock now)
    : transport_(transport), parameters_(parameters), now_(now ? std::move(now) : MonotonicClock(steady_seconds)) {
  events_ = transport_.writer<msg::Event>();
  transport::QosOverride facts_qos;
  facts_qos.deadline_s = parameters_.input_deadline_s;
  facts_ = transport_.reader<msg::SpatialFacts>(
      [this](const msg::SpatialFacts&) { on_sample(Watched::Perception); },
      [this](const transport::ReaderStatus& s) { on_status(Watched::Perception, s); }, facts_qos);
  transport::QosOverride joints_qos;
  joints_qos.deadline_s = parameters_.input_deadline_s;
  joints_ = transport_.reader<msg::JointState>([this](const msg::JointState& j) { on_joint_state(j.stamp_ns); },
                                               [this](const transport::ReaderStatus& s) { on_status(Watched::Twin, s); },
                                               joints_qos);
  heartbeats_ = transport_.reader<msg::Heartbeat>([this](const msg::Heartbeat& h) { on_heartbeat(h); },
                                                  [this](const transport::ReaderStatus& s) { on_heartbeat_status(s); });
  // PlanResult comes only when asked for, so no deadline: its writer's liveliness says
  // when the planner process is gone; a result, or its heartbeat, says it is back.
  plans_ = transport_.reader<msg::PlanResult>([this](const msg::PlanResult&) { on_sample(Watched::Planner); },
                                              [this](const transport::ReaderStatus& s) { on_status(Watched::Planner, s); });
}

FailsafeMonitor::~FailsafeMonitor() = default;

FailsafeStep FailsafeMonitor::step(const msg::Clock& clock) {
  realtime_ = clock.mode == msg::ClockMode::RealTime;
  paused_ = clock.paused;
  stamp_ns_ = clock.stamp_ns;
  if (!realtime_ || paused_) stream_missed_.fill(false);
  evaluate();
  update_degraded();
  FailsafeStep out;
  out.stop = stopped_;
  if (resumed_) {
    out.resumed = true;
    out.stopped_for_s = std::max(0.0, static_cast<double>(clock.stamp_ns) * 1e-9 - stopped_at_sim_s_);
    resumed_ = false;
  }
  out.planner_restarted = planner_restarted_;
  planner_restarted_ = false;
  return out;
}

void FailsafeMonitor::on_status(Watched stream, const transport::ReaderStatus& status) {
  if (!parameters_.enabled || !realtime_ || paused_) return;
  // The planner's writers alive again (a restarted process, or a stall that ended):
  // it can answer; a data stream is back only with its next sample.
  if (stream == Watched::Planner && status.kind == transport::StatusKind::LivelinessRegained) {
    on_sample(Watched::Planner);
    return;
  }
  const bool missed = status.kind == transport::StatusKind::DeadlineMissed ||
                      (status.kind == transport::StatusKind::LivelinessLost && status.alive_writers == 0);
  if (!missed) return;
  if (status.kind == transport::StatusKind::DeadlineMissed) {
    ++deadline_misses_[static_cast<std::size_t>(stream)];
    ++window_misses_[static_cast<std::size_t>(stream)];
  }
  stream_missed_[static_cast<std::size_t>(stream)] = true;
  evaluate();
}

void FailsafeMonitor::on_sample(Watched stream) {
  auto& missed = stream_missed_[static_cast<std::size_t>(stream)];
  if (!missed) return;
  missed = false;
  evaluate();
}

void FailsafeMonitor::on_joint_state(std::int64_t stamp_ns) {
  if (parameters_.enabled && realtime_ && !paused_ && parameters_.physics_step_s > 0) {
    ++joints_seen_;
    ++window_seen_;
    if (last_joint_stamp_ns_ >= 0 && stamp_ns > last_joint_stamp_ns_) {
      // Steps between this sample and the last one seen, less one: those never seen.
      // A jump of more than a second is a restart or a reload, not a loss.
      const double steps = static_cast<double>(stamp_ns - last_joint_stamp_ns_) * 1e-9 / parameters_.physics_step_s;
      if (steps <= 1.0 / parameters_.physics_step_s) {
        const auto unseen = std::max<std::int64_t>(0, std::llround(steps) - 1);
        joints_unseen_ += unseen;
        window_unseen_ += unseen;
      }
    }
  }
  last_joint_stamp_ns_ = stamp_ns;
  on_sample(Watched::Twin);
}

void FailsafeMonitor::update_degraded() {
  if (!parameters_.enabled || !realtime_ || paused_) {
    window_start_s_ = -1.0;  // a window covers real-time running only
    return;
  }
  const double now = now_();
  if (window_start_s_ < 0 || now < window_start_s_) {
    window_start_s_ = now;
    window_misses_.fill(0);
    window_seen_ = window_unseen_ = 0;
    return;
  }
  const double span = now - window_start_s_;
  if (span < 1.0) return;
  const std::int64_t expected = window_seen_ + window_unseen_;
  const double unseen = expected > 0 ? static_cast<double>(window_unseen_) / static_cast<double>(expected) : 0.0;
  std::int64_t misses = 0;
  for (auto m : window_misses_) misses += m;
  const bool bad = misses > 0 || unseen > parameters_.degraded_loss_fraction;
  char text[256];
  std::snprintf(text, sizeof text, "JointState %.1f %% unseen (%lld of %lld) in %.1f s; deadline misses: perception %lld, twin %lld",
                100.0 * unseen, static_cast<long long>(window_unseen_), static_cast<long long>(expected), span,
                static_cast<long long>(window_misses_[static_cast<std::size_t>(Watched::Perception)]),
                static_cast<long long>(window_misses_[static_cast<std::size_t>(Watched::Twin)]));
  if (bad) {
    clean_windows_ = 0;
    if (!degraded_) {
      degraded_ = true;
      publish(msg::EventLevel::Warning, "degraded", text);
    }
  } else if (degraded_ && ++clean_windows_ >= 3) {
    degraded_ = false;
    clean_windows_ = 0;
    publish(msg::EventLevel::Info, "degraded_cleared", std::string("links back to normal: ") + text);
  }
  window_start_s_ = now;
  window_misses_.fill(0);
  window_seen_ = window_unseen_ = 0;
}

void FailsafeMonitor::on_heartbeat(const msg::Heartbeat& heartbeat) {
  auto [it, added] = nodes_.try_emplace(heartbeat.node);
  NodeBeat& beat = it->second;
  if (!added && beat.pid != heartbeat.pid && heartbeat.node == to_string(Watched::Planner))
    planner_restarted_ = true;  // a new planner process never saw the pending request
  beat.pid = heartbeat.pid;
  beat.last_beat_s = now_();
  beat.stopping = heartbeat.state == "stopping";
  // A beat of a process that has writers again (the planner restarted) ends the
  // silence its lost writers began.
  if (heartbeat.node == to_string(Watched::Planner) && !beat.stopping)
    stream_missed_[static_cast<std::size_t>(Watched::Planner)] = false;
  evaluate();
}

void FailsafeMonitor::on_heartbeat_status(const transport::ReaderStatus& status) {
  if (status.kind != transport::StatusKind::LivelinessLost) return;
  liveliness_lost_at_s_ = now_();
  evaluate();
}

void FailsafeMonitor::evaluate() {
  if (!parameters_.enabled) return;
  const double now = now_();
  // Why a watched process is dead, or "" when it is not (or not known yet).
  const auto dead = [&](Watched w) -> std::string {
    if (!realtime_) return "";
    const auto it = nodes_.find(to_string(w));
    if (it == nodes_.end()) return "";
    const NodeBeat& b = it->second;
    if (b.stopping) return "its process stopped";
    if (liveliness_lost_at_s_ >= 0 && b.last_beat_s < liveliness_lost_at_s_ &&
        now - liveliness_lost_at_s_ >= parameters_.liveliness_grace_s)
      return "its process lost liveliness";
    if (now - b.last_beat_s > parameters_.heartbeat_timeout_s)
      return "no heartbeat for " + seconds(now - b.last_beat_s);
    return "";
  };
  {
    std::string why = dead(Watched::Perception);
    if (why.empty() && stream_missed_[static_cast<std::size_t>(Watched::Perception)])
      why = "no SpatialFacts for " + milliseconds(parameters_.input_deadline_s);
    set_silent(Watched::Perception, !why.empty(), why);
  }
  set_silent(Watched::Twin, stream_missed_[static_cast<std::size_t>(Watched::Twin)],
             "no JointState for " + milliseconds(parameters_.input_deadline_s));
  {
    std::string why = dead(Watched::Planner);
    if (why.empty() && stream_missed_[static_cast<std::size_t>(Watched::Planner)])
      why = "its PlanResult writer lost liveliness";
    set_silent(Watched::Planner, !why.empty(), why);
  }

  bool any = false;
  for (bool s : silent_) any = any || s;
  if (any == stopped_) {
    if (any) {
      reason_.clear();
      for (int i = 0; i < kWatchedCount; ++i)
        if (silent_[static_cast<std::size_t>(i)])
          reason_ += (reason_.empty() ? "" : "; ") + std::string(to_string(static_cast<Watched>(i))) + " silent (" +
                     why_[static_cast<std::size_t>(i)] + ")";
    }
    return;
  }
  const double sim_s = static_cast<double>(stamp_ns_) * 1e-9;
  if (any) {
    stopped_ = true;
    stopped_at_sim_s_ = sim_s;
    ++stops_;
    evaluate();  // fills reason_ (any == stopped_ now)
    return;
  }
  stopped_ = false;
  reason_.clear();
  resumed_ = true;
}

void FailsafeMonitor::set_silent(Watched w, bool silent, const std::string& why) {
  const auto i = static_cast<std::size_t>(w);
  if (silent_[i] == silent) {
    if (silent) why_[i] = why;
    return;
  }
  silent_[i] = silent;
  const std::string name(to_string(w));
  if (silent) {
    why_[i] = why;
    publish(msg::EventLevel::Warning, "failsafe", name + " silent (" + why + "): stopping the arm");
  } else {
    why_[i].clear();
    publish(msg::EventLevel::Info, "failsafe_cleared", name + " is back: resuming");
  }
}

void FailsafeMonitor::publish(msg::EventLevel level, const char* kind, const std::string& detail) {
  std::fprintf(stderr, "heed-controller: %s: %s\n", kind, detail.c_str());
  msg::Event e;
  e.stamp_ns = stamp_ns_;
  e.source = "controller";
  e.level = level;
  e.kind = kind;
  e.detail = detail;
  events_.publish(e);
}

}  // namespace heed::controller
