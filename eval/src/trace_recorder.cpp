#include "heed/eval/trace_recorder.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <cstdlib>

namespace heed::eval {

TraceRecorder::TraceRecorder(transport::Transport& t) {
  rows_.reserve(20000);
  attention_ = t.reader<msg::AttentionState>([this](const msg::AttentionState& s) {
    TraceRow r = last_facts_;
    r.t_s = static_cast<double>(s.stamp_ns) * 1e-9;
    r.state = static_cast<std::uint8_t>(s.state);
    r.alpha = s.alpha;
    r.alpha_s = s.alpha_s;
    r.tau = s.tau;
    for (std::size_t b = 0; b < msg::kBehaviourCount; ++b) {
      r.period[b] = static_cast<std::int16_t>(s.behaviours[b].period);
      r.activated[b] = s.behaviours[b].activated ? 1 : 0;
      r.released[b] = s.behaviours[b].released ? 1 : 0;
    }
    rows_.push_back(r);
  });
  facts_ = t.reader<msg::SpatialFacts>([this](const msg::SpatialFacts& f) {
    const msg::HumanFacts* nearest = nullptr;
    for (const auto& h : f.humans)
      if (h.tracked && (nearest == nullptr || h.distance_human_robot < nearest->distance_human_robot)) nearest = &h;
    last_facts_.pelvis_distance_m = nearest != nullptr ? nearest->distance_robot_pelvis : -1.0;
    last_facts_.body_distance_m = nearest != nullptr ? nearest->distance_human_robot : -1.0;
    last_facts_.visibility = nearest != nullptr ? nearest->visibility_of_robot : 1.0;
    const auto& v = f.end_effector_velocity;
    last_facts_.ee_speed_mps = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  });
}

Status TraceRecorder::write_csv(const std::string& path) const {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return Error{"cannot write " + path};
  std::fprintf(f, "t_s,state,alpha,alpha_s,tau");
  for (int b = 0; b < msg::kBehaviourCount; ++b) {
    const char* n = msg::behaviour_name(static_cast<msg::BehaviourId>(b)).data();
    std::fprintf(f, ",%s_period,%s_activated,%s_released", n, n, n);
  }
  std::fprintf(f, ",pelvis_distance_m,body_distance_m,visibility,ee_speed_mps\n");
  for (const auto& r : rows_) {
    std::fprintf(f, "%.3f,%d,%.4f,%.4f,%.4f", r.t_s, r.state, r.alpha, r.alpha_s, r.tau);
    for (std::size_t b = 0; b < msg::kBehaviourCount; ++b)
      std::fprintf(f, ",%d,%d,%d", r.period[b], r.activated[b], r.released[b]);
    std::fprintf(f, ",%.4f,%.4f,%.4f,%.4f\n", r.pelvis_distance_m, r.body_distance_m, r.visibility, r.ee_speed_mps);
  }
  if (std::fclose(f) != 0) return Error{"cannot write " + path};
  return {};
}

std::vector<TraceRow> read_trace_csv(const std::string& path) {
  std::vector<TraceRow> rows;
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return rows;
  while (std::getline(in, line)) {
    constexpr std::size_t kColumns = 5 + 3 * msg::kBehaviourCount + 4;
    std::array<double, kColumns> v{};
    const char* p = line.c_str();
    std::size_t n = 0;
    while (n < kColumns) {
      char* end = nullptr;
      v[n++] = std::strtod(p, &end);
      if (end == p || (*end != ',' && *end != '\0')) break;
      p = *end == ',' ? end + 1 : end;
      if (*end == '\0') break;
    }
    if (n != kColumns) continue;
    TraceRow r;
    r.t_s = v[0];
    r.state = static_cast<std::uint8_t>(v[1]);
    r.alpha = v[2];
    r.alpha_s = v[3];
    r.tau = v[4];
    for (std::size_t b = 0; b < msg::kBehaviourCount; ++b) {
      r.period[b] = static_cast<std::int16_t>(v[5 + 3 * b]);
      r.activated[b] = static_cast<std::uint8_t>(v[6 + 3 * b]);
      r.released[b] = static_cast<std::uint8_t>(v[7 + 3 * b]);
    }
    const std::size_t k = 5 + 3 * msg::kBehaviourCount;
    r.pelvis_distance_m = v[k];
    r.body_distance_m = v[k + 1];
    r.visibility = v[k + 2];
    r.ee_speed_mps = v[k + 3];
    rows.push_back(r);
  }
  return rows;
}

}  // namespace heed::eval
