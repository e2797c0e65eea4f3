// The mirror twin's TwinDivergence over DDS (loopback, a domain of its own): every
// field, the predicted arm's link poses included, survives the round trip between two
// participants, and its JSON form (dashboard, recorder) carries them too.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <vector>

#include <nlohmann/json.hpp>

#include "heed/core/dds_transport.hpp"
#include "heed/core/message_json.hpp"

namespace heed {
namespace {

using namespace std::chrono_literals;

msg::TwinDivergence sample() {
  msg::TwinDivergence d;
  d.stamp_ns = 4'200'000'000;
  d.joint_error = {0.001, -0.002, 0, 0, 0, 0, 0.0035};
  d.max_joint_error = 0.0035;
  d.end_effector_error = 0.0021;
  d.predicted_min_separation = 0.41;
  d.actual_min_separation = 0.4;
  d.horizon_s = 0.1;
  d.predicted_links = std::vector<msg::Pose>(10);
  d.predicted_links[9].position = {0.5, -0.25, 0.75};
  d.predicted_links[9].orientation = {0, 0, 0.7071, 0.7071};
  return d;
}

TEST(MirrorDds, TwinDivergenceRoundTripsWithThePredictedArm) {
  const int domain = 1 + static_cast<int>((static_cast<long>(::getpid()) * 13) % 230);
  transport::DdsOptions oa, ob;
  oa.node_name = "mirror";
  ob.node_name = "web";
  oa.domain_id = ob.domain_id = domain;
  transport::DdsTransport a(oa), b(ob);
  std::vector<msg::TwinDivergence> seen;
  auto reader = b.reader<msg::TwinDivergence>([&](const msg::TwinDivergence& d) { seen.push_back(d); });
  auto writer = a.writer<msg::TwinDivergence>();
  const msg::TwinDivergence d = sample();
  // Best effort: publish until one arrives (bounded).
  const auto end = std::chrono::steady_clock::now() + 30s;
  while (seen.empty() && std::chrono::steady_clock::now() < end) {
    writer.publish(d);
    b.wait(10ms);
  }
  ASSERT_FALSE(seen.empty()) << "domain " << domain;
  const auto& got = seen.front();
  EXPECT_EQ(got.stamp_ns, d.stamp_ns);
  EXPECT_EQ(got.joint_error, d.joint_error);
  EXPECT_EQ(got.max_joint_error, d.max_joint_error);
  EXPECT_EQ(got.end_effector_error, d.end_effector_error);
  EXPECT_EQ(got.predicted_min_separation, 0.41);
  EXPECT_EQ(got.actual_min_separation, 0.4);
  EXPECT_EQ(got.horizon_s, 0.1);
  ASSERT_EQ(got.predicted_links.size(), 10u);
  EXPECT_EQ(got.predicted_links[9].position, d.predicted_links[9].position);
  EXPECT_EQ(got.predicted_links[9].orientation, d.predicted_links[9].orientation);
}

TEST(MirrorDds, TwinDivergenceJsonCarriesThePredictedArm) {
  nlohmann::json j;
  msg::to_json(j, sample());
  const std::string text = j.dump();
  EXPECT_NE(text.find("\"predicted_links\""), std::string::npos) << text;
  EXPECT_NE(text.find("0.7071"), std::string::npos) << text;
}

}  // namespace
}  // namespace heed
