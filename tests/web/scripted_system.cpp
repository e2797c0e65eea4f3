// A scripted heed system for the web tests: the real WebNode and servers on the
// in-process transport, fed by a publisher that plays a fixed, deterministic story
// (an arm swinging, a human walking up and looking, behaviours firing at changing
// periods, the executive switching task, events) and answers ScenarioControl with
// ScenarioStatus like a twin would (a new session id on Load/Reset).
//
//   web_scripted_system --http-port 0 --foxglove-port 0 --token T --ready-json
//                       [--record FILE.mcap] [--duration S] [--mirror]
// (--mirror: a mirror twin's TwinDivergence too, about 10 Hz, its arm 4 cm beside the robot's)
// prints {"http_port":…,"foxglove_port":…,"token":…} once listening, and runs until
// --duration has passed (default: forever) or it is killed (SIGTERM closes cleanly).
#include <chrono>
#include <cmath>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "heed/core/config.hpp"
#include "heed/core/inproc_transport.hpp"
#include "heed/web/app.hpp"

using namespace heed;
using namespace std::chrono;

namespace {

struct Script {
  explicit Script(transport::Transport& t)
      : transport(t),
        attention(t.writer<msg::AttentionState>()),
        world(t.writer<msg::WorldTruth>()),
        joints(t.writer<msg::JointState>()),
        facts(t.writer<msg::SpatialFacts>()),
        events(t.writer<msg::Event>()),
        status(t.writer<msg::ScenarioStatus>()),
        clock(t.writer<msg::Clock>()),
        controls(t.reader<msg::ScenarioControl>([this](const msg::ScenarioControl& c) { on_control(c); })) {
    publish_status("loaded");
  }

  void on_control(const msg::ScenarioControl& c) {
    using C = msg::ScenarioCommand;
    last_command = c.command_id;
    switch (c.command) {
      case C::Start: case C::Resume: running = true; publish_status("running"); break;
      case C::Pause: running = false; publish_status("paused"); break;
      case C::Stop: running = false; publish_status("done"); break;
      case C::Reset: running = false; t_sim = 0; ++session; publish_status("loaded"); break;
      case C::Load: running = false; scenario = c.argument; t_sim = 0; ++session; publish_status("loaded"); break;
      default: publish_status(running ? "running" : "paused"); break;
    }
    msg::Event e;
    e.stamp_ns = stamp();
    e.source = "scenario";
    e.kind = "command";
    e.detail = "applied " + std::to_string(static_cast<int>(c.command)) + " " + c.argument;
    events.publish(e);
  }

  std::int64_t stamp() const { return static_cast<std::int64_t>(t_sim * 1e9); }

  void publish_status(const std::string& state) {
    msg::ScenarioStatus s;
    s.stamp_ns = stamp();
    s.scenario = scenario;
    s.state = state;
    s.last_command_id = last_command;
    s.session_id = "session-" + std::to_string(session);
    status.publish(s);
  }

  // Called every loop: advances the story in 10 ms steps of wall time while running.
  void step() {
    const auto now = steady_clock::now();
    // Publish at least the scene even when paused, so a page always has something.
    if (now < next) return;
    next = now + milliseconds(10);
    if (running) {
      t_sim += 0.01;
      ++tick;
    }
    const double t = t_sim;
    msg::Clock c;
    c.stamp_ns = stamp();
    c.step = tick * 10;
    c.paused = !running;
    clock.publish(c);

    msg::AttentionState a;
    a.stamp_ns = stamp();
    a.tick = tick;
    for (int b = 0; b < msg::kBehaviourCount; ++b) {
      auto& s = a.behaviours[static_cast<std::size_t>(b)];
      s.period = 2 + static_cast<int>(std::lround(8 * (0.5 + 0.5 * std::sin(0.7 * t + b))));
      counters[static_cast<std::size_t>(b)] = running ? counters[static_cast<std::size_t>(b)] + 1 : 0;
      s.activated = counters[static_cast<std::size_t>(b)] >= s.period;
      if (s.activated) counters[static_cast<std::size_t>(b)] = 0;
      s.counter = counters[static_cast<std::size_t>(b)];
      s.enabled = b < 3 || static_cast<int>(t / 4) % 4 == b - 3;
      s.released = s.enabled && b >= 2 && std::sin(1.3 * t + b) > 0.3;
      s.alpha = b == 2 ? 0.5 + 0.5 * std::cos(0.5 * t) : 1.0;
    }
    static const msg::ExecutiveState kStates[] = {msg::ExecutiveState::Pick, msg::ExecutiveState::Place,
                                                   msg::ExecutiveState::Give, msg::ExecutiveState::Receive};
    const auto phase = static_cast<std::size_t>(t / 4) % 4;
    a.state = running ? kStates[phase] : msg::ExecutiveState::Idle;
    a.task_human = "alice";
    a.task_object = phase % 2 == 0 ? "cube_1" : "basket";
    if (phase != last_phase) {
      a.switch_reason = "K_new_old = 1.4 > 1.2 (p_new 3, p_old 7)";
      msg::Event e;
      e.stamp_ns = stamp();
      e.source = "attention";
      e.kind = "task_switch";
      e.detail = "to " + std::to_string(phase) + ": K_new_old = 1.4";
      events.publish(e);
      last_phase = phase;
    }
    a.alpha = a.behaviours[2].alpha;
    a.alpha_s = 0.9 * last_alpha_s + 0.1 * a.alpha;
    last_alpha_s = a.alpha_s;
    a.tau = std::fmod(t, 4.0);
    a.progress = a.tau / 4.0;
    attention.publish(a);

    msg::JointState j;
    j.stamp_ns = stamp();
    for (int i = 0; i < msg::kArmJoints; ++i) j.position[static_cast<std::size_t>(i)] = 0.5 * std::sin(0.8 * t + i);
    j.gripper_opening = 0.04;
    joints.publish(j);

    if (tick % 2 == 0 || !running) {
      msg::WorldTruth w;
      w.stamp_ns = stamp();
      w.scenario = scenario;
      w.fixtures.push_back({"table", "table", {{0.7, 0, 0.35}, {0, 0, 0, 1}}, {0.8, 1.4, 0.7}});
      w.fixtures.push_back({"basket", "basket", {{0.6, -0.5, 0.78}, {0, 0, 0, 1}}, {0.25, 0.25, 0.15}});
      msg::ObjectTruth o;
      o.id = "cube_1";
      o.pose.position = {0.6, 0.3, 0.75};
      w.objects.push_back(o);
      o.id = "cylinder_1";
      o.shape = msg::ObjectShape::Cylinder;
      o.size = {0.03, 0.03, 0.12};
      o.pose.position = {0.8, 0.1, 0.76};
      w.objects.push_back(o);
      // A 7-link arm: a planar chain swinging about z.
      msg::Vec3 p{0, 0, 0.75};
      const double yaw = 0.6 * std::sin(0.8 * t);
      for (int i = 0; i < 8; ++i) {
        w.robot_links.push_back(msg::Pose{p, {0, 0, std::sin(yaw / 2), std::cos(yaw / 2)}});
        const double pitch = 0.4 + 0.3 * std::sin(0.8 * t + i);
        p = {p[0] + 0.12 * std::cos(pitch) * std::cos(yaw), p[1] + 0.12 * std::cos(pitch) * std::sin(yaw),
             p[2] + (i < 3 ? 0.12 * std::sin(pitch) : -0.03)};
      }
      msg::HumanTruth h;
      h.id = "alice";
      const double x = 2.0 - 0.6 * (0.5 + 0.5 * std::sin(0.3 * t));
      h.pelvis.position = {x, 0.2, 1.0};
      h.head = {x, 0.2, 1.65};
      const double look = std::sin(0.4 * t);
      h.gaze = {-std::cos(look), std::sin(look), -0.2};
      h.hands = {{{x - 0.2, 0.45, 1.0}, {x - 0.3, -0.05, 1.05}}};
      h.joints = {{"pelvis", h.pelvis.position}, {"neck", {x, 0.2, 1.5}}, {"head", h.head},
                  {"left_shoulder", {x, 0.4, 1.45}}, {"right_shoulder", {x, 0.0, 1.45}},
                  {"left_hand", h.hands[0]}, {"right_hand", h.hands[1]}};
      w.humans.push_back(h);
      world.publish(w);
      if (mirror && ++worlds % 5 == 0) {
        msg::TwinDivergence d;
        d.stamp_ns = stamp();
        d.predicted_links = w.robot_links;
        for (auto& l : d.predicted_links) l.position[1] += 0.04;
        d.max_joint_error = 0.004 + 0.002 * std::sin(t);
        d.joint_error[0] = d.max_joint_error;
        d.end_effector_error = 0.04;
        d.predicted_min_separation = x - 0.95;
        d.actual_min_separation = x - 0.9;
        divergence.publish(d);
      }

      msg::SpatialFacts f;
      f.stamp_ns = stamp();
      msg::HumanFacts hf;
      hf.id = "alice";
      hf.tracked = true;
      hf.pelvis = h.pelvis.position;
      hf.distance_robot_pelvis = x;
      hf.distance_human_robot = x - 0.9;
      hf.gaze = h.gaze;
      f.humans.push_back(hf);
      f.end_effector = p;
      facts.publish(f);
    }
  }

  transport::Transport& transport;
  transport::Writer<msg::AttentionState> attention;
  transport::Writer<msg::WorldTruth> world;
  transport::Writer<msg::JointState> joints;
  transport::Writer<msg::SpatialFacts> facts;
  transport::Writer<msg::Event> events;
  transport::Writer<msg::ScenarioStatus> status;
  transport::Writer<msg::Clock> clock;
  transport::Reader<msg::ScenarioControl> controls;
  bool mirror = false;
  transport::Writer<msg::TwinDivergence> divergence;
  int worlds = 0;
  bool running = false;
  double t_sim = 0;
  std::int64_t tick = 0;
  std::int64_t last_command = 0;
  int session = 1;
  std::string scenario = "scripted";
  std::array<int, msg::kBehaviourCount> counters{};
  std::size_t last_phase = 99;
  double last_alpha_s = 1.0;
  steady_clock::time_point next = steady_clock::now();
};

}  // namespace

int main(int argc, char** argv) {
  // Our own options first; the rest are heed-web's.
  double duration_s = 0;
  bool autostart = false;
  bool mirror = false;
  std::vector<char*> rest{argv[0]};
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--duration") == 0 && i + 1 < argc) {
      duration_s = std::atof(argv[++i]);
    } else if (std::strcmp(argv[i], "--autostart") == 0) {
      autostart = true;
    } else if (std::strcmp(argv[i], "--mirror") == 0) {
      mirror = true;
    } else {
      rest.push_back(argv[i]);
    }
  }
  web::WebAppOptions app;
  if (auto exit = web::parse_web_args(static_cast<int>(rest.size()), rest.data(), app)) return *exit;
  const auto config = config::Config::load_default();
  auto bus = transport::make_bus();
  transport::InprocTransport web_transport(bus, "web");
  transport::InprocTransport script_transport(bus, "script");
  Script script(script_transport);
  script.running = autostart;
  if (mirror) {
    script.mirror = true;
    script.divergence = script_transport.writer<msg::TwinDivergence>();
  }
  std::atomic<bool> stop{false};
  const auto end = steady_clock::now() + duration_cast<steady_clock::duration>(duration<double>(duration_s));
  return web::run_web(web_transport, config, app, stop, [&] {
    script_transport.poll();
    script.step();
    if (duration_s > 0 && steady_clock::now() > end) stop = true;
  });
}
