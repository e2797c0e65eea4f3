#include "run_observer.hpp"

#include <algorithm>
#include <cstdio>

#include <nlohmann/json.hpp>

namespace heed::cli {
namespace {

const char* task_name(msg::ExecutiveState s) {
  switch (s) {
    case msg::ExecutiveState::Pick: return "pick";
    case msg::ExecutiveState::Place: return "place";
    case msg::ExecutiveState::Give: return "give";
    case msg::ExecutiveState::Receive: return "receive";
    default: return "idle";
  }
}

const char* kBehaviourNames[msg::kBehaviourCount] = {"search", "track", "avoid", "pick", "place", "give", "receive"};

int dominant_index(const std::string& task) {
  for (int i = 3; i < msg::kBehaviourCount; ++i)
    if (task == kBehaviourNames[i]) return i;
  return -1;
}

}  // namespace

RunObserver::RunObserver(transport::Transport& t, std::string scenario, long seed, Expectations expect,
                         double duration_limit_s)
    : scenario_(std::move(scenario)), seed_(seed), expect_(std::move(expect)), duration_limit_s_(duration_limit_s) {
  attention_ = t.reader<msg::AttentionState>([this](const msg::AttentionState& s) { on_attention(s); });
  facts_ = t.reader<msg::SpatialFacts>([this](const msg::SpatialFacts& f) { on_facts(f); });
  events_ = t.reader<msg::Event>([this](const msg::Event& e) { on_event(e); });
  status_ = t.reader<msg::ScenarioStatus>([this](const msg::ScenarioStatus& s) { twin_state_ = s.state; });
}

void RunObserver::on_clock(const msg::Clock& clock) { now_s_ = static_cast<double>(clock.stamp_ns) * 1e-9; }

void RunObserver::on_attention(const msg::AttentionState& s) {
  const double t = static_cast<double>(s.stamp_ns) * 1e-9;
  now_s_ = std::max(now_s_, t);
  ++ticks_;
  const std::string task = task_name(s.state);
  if (phases_.empty() || phases_.back().task != task || phases_.back().human != s.task_human ||
      phases_.back().object != s.task_object) {
    if (!phases_.empty() && phases_.back().outcome == "running") phases_.back().outcome = "done";
    PhaseFigures p;
    p.task = task;
    p.human = s.task_human;
    p.object = s.task_object;
    p.start_s = t;
    phases_.push_back(p);
  }
  auto& p = phases_.back();
  ++p.ticks;
  p.duration_s = t - p.start_s + 0.01;
  for (int b = 0; b < msg::kBehaviourCount; ++b)
    if (s.behaviours[static_cast<std::size_t>(b)].activated) {
      ++activations_[static_cast<std::size_t>(b)];
      ++p.activations[static_cast<std::size_t>(b)];
    }
  p.attenuation_sum += 1.0 - std::clamp(s.alpha, -1.0, 1.0);
}

void RunObserver::on_facts(const msg::SpatialFacts& f) {
  bool contact = false;
  for (const auto& h : f.humans) {
    if (!h.tracked) continue;
    min_separation_ = std::min(min_separation_, h.distance_human_robot);
    if (h.distance_human_robot <= 0.0) contact = true;
  }
  if (contact && !in_contact_) ++contacts_;
  in_contact_ = contact;
}

void RunObserver::on_event(const msg::Event& e) {
  const std::string kind = e.kind;
  if (print_events_)
    std::fprintf(stderr, "%8.3f %-10s %-8s %-14s %s\n", static_cast<double>(e.stamp_ns) * 1e-9, e.source.c_str(),
                 e.level == msg::EventLevel::Error ? "ERROR" : e.level == msg::EventLevel::Warning ? "warning" : "info",
                 kind.c_str(), e.detail.c_str());
  if (kind == "task_switch") {
    ++task_switches_;
    if (!phases_.empty()) phases_.back().outcome = "switched";
  } else if (kind == "abort" || kind == "hold") {
    if (!phases_.empty() && phases_.back().outcome == "running") phases_.back().outcome = "aborted";
  } else if (kind == "task_failed") {
    failures_.push_back(e.detail);
    if (!phases_.empty()) phases_.back().outcome = "failed";
  } else if (kind == "task_done") {
    completed_.push_back(e.detail.substr(0, e.detail.find(' ')));
    // The expected sequence, in order, as a prefix of what was completed.
    if (!expect_.tasks.empty() && completed_.size() >= expect_.tasks.size() && expected_done_at_ < 0 &&
        std::equal(expect_.tasks.begin(), expect_.tasks.end(), completed_.begin()))
      expected_done_at_ = now_s_;
  } else if (kind == "contact") {
    ++contacts_;
  }
}

bool RunObserver::done() const {
  if (expected_done_at_ >= 0 && now_s_ - expected_done_at_ >= 1.0) return true;
  if (now_s_ >= duration_limit_s_) return true;
  return twin_state_ == "done" || twin_state_.rfind("failed", 0) == 0;
}

std::string RunObserver::failure() const {
  std::vector<std::string> why;
  if (!expect_.tasks.empty() && expected_done_at_ < 0) {
    std::string got, want;
    for (const auto& t : completed_) got += (got.empty() ? "" : ",") + t;
    for (const auto& t : expect_.tasks) want += (want.empty() ? "" : ",") + t;
    why.push_back("tasks completed [" + got + "], expected [" + want + "]");
  }
  if (!failures_.empty()) why.push_back("task failed: " + failures_.front());
  const double max_contacts = expect_.max_contacts.value_or(0.0);
  if (static_cast<double>(contacts_) > max_contacts)
    why.push_back(std::to_string(contacts_) + " contact(s) with a human");
  if (expect_.min_separation_m && min_separation_ < *expect_.min_separation_m)
    why.push_back("minimum separation " + std::to_string(min_separation_) + " m < expected " +
                  std::to_string(*expect_.min_separation_m) + " m");
  if (expect_.max_task_switches && static_cast<double>(task_switches_) > *expect_.max_task_switches)
    why.push_back(std::to_string(task_switches_) + " task switches > expected at most " +
                  std::to_string(static_cast<int>(*expect_.max_task_switches)));
  if (twin_state_.rfind("failed", 0) == 0) why.push_back("twin: " + twin_state_);
  std::string out;
  for (const auto& w : why) out += (out.empty() ? "" : "; ") + w;
  return out;
}

bool RunObserver::success() const {
  const bool ok = failure().empty();
  return expect_.success.value_or(true) ? ok : !ok;
}

std::string RunObserver::json() const {
  using nlohmann::json;
  json activations = json::object();
  for (int b = 0; b < msg::kBehaviourCount; ++b) activations[kBehaviourNames[b]] = activations_[static_cast<std::size_t>(b)];
  json phases = json::array();
  for (const auto& p : phases_) {
    if (p.task == "idle") continue;
    const int dom = dominant_index(p.task);
    const double ticks = std::max<double>(1.0, static_cast<double>(p.ticks));
    phases.push_back({{"task", p.task},
                      {"human", p.human},
                      {"object", p.object},
                      {"start_s", p.start_s},
                      {"duration_s", p.duration_s},
                      {"outcome", p.outcome},
                      {"ticks", p.ticks},
                      {"activation_rate_dominant", dom >= 0 ? static_cast<double>(p.activations[static_cast<std::size_t>(dom)]) / ticks : 0.0},
                      {"activation_rate_avoid", static_cast<double>(p.activations[2]) / ticks},
                      {"velocity_attenuation", p.attenuation_sum / ticks}});
  }
  const std::string why = failure();
  json out{{"scenario", scenario_},
           {"seed", seed_},
           {"success", success()},
           {"duration_s", now_s_},
           {"ticks", ticks_},
           {"activations", activations},
           {"phases", phases},
           {"tasks_completed", completed_},
           {"min_separation_m", min_separation_ < 1e8 ? json(min_separation_) : json(nullptr)},
           {"contacts", contacts_},
           {"task_switches", task_switches_},
           {"failure", why.empty() ? json(nullptr) : json(why)}};
  return out.dump(2);
}

}  // namespace heed::cli
