// PlannerNode in worker mode (a plan runs on a worker thread): a newer request
// cancels the running plan mid-plan, the newest is then planned; an unsolvable request
// is answered with its reason; the node never hangs (every wait here is bounded, and
// generous, for a loaded CI machine).
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "heed/core/inproc_transport.hpp"
#include "heed/planner/planner_node.hpp"

namespace heed::planner {
namespace {

using Clock = std::chrono::steady_clock;

class PlannerWorkerTest : public ::testing::Test {
 protected:
  model::RobotModel model = model::RobotModel::load_default();
  std::shared_ptr<transport::Bus> bus = transport::make_bus();
  transport::InprocTransport planner_side{bus, "planner"};
  transport::InprocTransport client_side{bus, "controller"};
  std::unique_ptr<PlannerNode> node;
  transport::Writer<msg::PlanRequest> requests = client_side.writer<msg::PlanRequest>();
  transport::Writer<msg::SpatialFacts> facts = client_side.writer<msg::SpatialFacts>();
  std::vector<msg::PlanResult> results;
  transport::Reader<msg::PlanResult> reader =
      client_side.reader<msg::PlanResult>([this](const msg::PlanResult& r) { results.push_back(r); });
  std::atomic<bool> slow{false};

  void SetUp() override {
    PlanServiceOptions options;
    options.path.timeout_s = 30.0;  // the slow plan would run this long if not cancelled
    PlannerNodeOptions node_options;
    node_options.worker_thread = true;
    node = std::make_unique<PlannerNode>(planner_side, model, options, node_options);
    // A cost that takes 5 ms per state while `slow` is set: a plan that cannot finish
    // before the test cancels it.
    node->service().path_planner().set_cost([this](const model::JointVector& q) {
      if (slow.load()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
      return 0.1 * std::abs(q[0]);
    });
    msg::SpatialFacts w;
    msg::FixtureFacts table;
    table.id = "table";
    table.kind = "table";
    table.pose.position = {0.4, 0.0, -0.4};
    table.size = {1.2, 1.6, 0.8};
    w.fixtures.push_back(table);
    facts.publish(w);
  }

  msg::PlanRequest request(std::int64_t id, double a1_goal) {
    const model::JointVector rest = model.rest_posture();
    msg::PlanRequest r;
    r.request_id = id;
    for (int j = 0; j < 7; ++j) r.start[static_cast<std::size_t>(j)] = rest[j];
    r.start[0] = 0.8;
    msg::ArmVector goal = r.start;
    goal[0] = a1_goal;
    r.goals = {goal};
    // A human in the interaction space: the plan is made in cost space.
    msg::HumanFacts h;
    h.id = "h1";
    h.tracked = true;
    h.pelvis = {1.5, 0.5, 1.0};
    h.gaze = {-1, 0, 0};
    r.humans = {h};
    r.use_cost = true;
    return r;
  }

  void step() {
    planner_side.poll();
    msg::Clock clock;
    clock.step = 1;
    node->on_clock(clock);
    client_side.poll();
  }

  // Steps until `count` results arrived or 60 s passed.
  void step_until(std::size_t count) {
    const auto give_up = Clock::now() + std::chrono::seconds(60);
    while (results.size() < count && Clock::now() < give_up) {
      step();
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
};

TEST_F(PlannerWorkerTest, ANewerRequestCancelsTheRunningPlanAndIsPlannedNext) {
  slow = true;
  requests.publish(request(1, -0.8));
  step();  // request 1 starts on the worker
  const auto give_up = Clock::now() + std::chrono::seconds(30);
  while (!node->busy() && Clock::now() < give_up) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // well into planning
  ASSERT_TRUE(results.empty());
  slow = false;
  const auto sent = Clock::now();
  requests.publish(request(2, -0.5));
  step_until(2);
  const double waited = std::chrono::duration<double>(Clock::now() - sent).count();
  ASSERT_EQ(results.size(), 2u);
  EXPECT_EQ(results[0].request_id, 1);
  EXPECT_EQ(results[0].status, msg::PlanStatus::Cancelled) << results[0].reason;
  EXPECT_FALSE(results[0].reason.empty());
  EXPECT_EQ(results[1].request_id, 2);
  EXPECT_EQ(results[1].status, msg::PlanStatus::Ok) << results[1].reason;
  // Far below the 30 s the first plan would have run.
  EXPECT_LT(waited, 20.0);
  std::printf("cancelled the running plan after %.3f s of it; the newer plan answered %.3f s after it was sent\n",
              results[0].planning_time_s, waited);
}

TEST_F(PlannerWorkerTest, UnsolvableRequestsAreAnsweredWithTheirReason) {
  auto in_table = request(1, -0.8);
  in_table.goals[0][1] = 2.0;
  requests.publish(in_table);
  step_until(1);
  ASSERT_EQ(results.size(), 1u);
  EXPECT_EQ(results[0].status, msg::PlanStatus::GoalInCollision);
  EXPECT_FALSE(results[0].reason.empty());

  auto start_in_table = request(2, -0.8);
  start_in_table.start[1] = 2.0;
  requests.publish(start_in_table);
  step_until(2);
  ASSERT_EQ(results.size(), 2u);
  // A start in the table is left along the way out of contact (planner.escape.*), from
  // the start itself: the answer is a plan whose path begins where the arm is.
  ASSERT_EQ(results[1].status, msg::PlanStatus::Ok) << results[1].reason;
  ASSERT_FALSE(results[1].path.empty());
  for (std::size_t j = 0; j < results[1].path.front().size(); ++j)
    EXPECT_NEAR(results[1].path.front()[j], start_in_table.start[j], 1e-9) << "joint " << j;

  auto no_ik = request(3, 0.0);
  no_ik.goals.clear();
  no_ik.target.position = {3.0, 0.0, 0.5};
  no_ik.target.orientation = {0, 0, 0, 1};
  requests.publish(no_ik);
  step_until(3);
  ASSERT_EQ(results.size(), 3u);
  EXPECT_EQ(results[2].status, msg::PlanStatus::NoIk);
}

TEST_F(PlannerWorkerTest, DestroyingTheNodeStopsARunningPlan) {
  slow = true;
  requests.publish(request(1, -0.8));
  step();
  const auto give_up = Clock::now() + std::chrono::seconds(30);
  while (!node->busy() && Clock::now() < give_up) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  const auto t0 = Clock::now();
  node.reset();
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 20.0);
}

}  // namespace
}  // namespace heed::planner
