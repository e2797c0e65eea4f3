#include <gtest/gtest.h>

#include "heed/core/inproc_transport.hpp"

using namespace heed;
using transport::InprocTransport;

TEST(InprocTransport, SamplesReachEveryReaderInPublicationOrderOnPoll) {
  auto bus = transport::make_bus();
  InprocTransport a(bus, "a"), b(bus, "b");
  std::vector<std::int64_t> seen;
  auto reader = b.reader<msg::JointState>([&](const msg::JointState& s) { seen.push_back(s.stamp_ns); });
  auto writer = a.writer<msg::JointState>();
  for (int i = 1; i <= 3; ++i) {
    msg::JointState s;
    s.stamp_ns = i;
    writer.publish(s);
  }
  EXPECT_TRUE(seen.empty()) << "delivery happens in poll(), not in publish()";
  EXPECT_EQ(b.poll(), 3);
  EXPECT_EQ(seen, (std::vector<std::int64_t>{1, 2, 3}));
  EXPECT_EQ(a.published_count(), 3);
  EXPECT_EQ(b.delivered_count(), 3);
}

TEST(InprocTransport, TransientLocalTopicGivesLateReaderTheLastSample) {
  auto bus = transport::make_bus();
  InprocTransport a(bus, "a"), b(bus, "b");
  auto writer = a.writer<msg::AttentionState>();
  msg::AttentionState s;
  s.tick = 41;
  writer.publish(s);
  s.tick = 42;
  writer.publish(s);
  std::vector<std::int64_t> seen;
  auto reader = b.reader<msg::AttentionState>([&](const msg::AttentionState& x) { seen.push_back(x.tick); });
  b.poll();
  EXPECT_EQ(seen, (std::vector<std::int64_t>{42}));
}

TEST(InprocTransport, VolatileTopicGivesLateReaderNothing) {
  auto bus = transport::make_bus();
  InprocTransport a(bus, "a"), b(bus, "b");
  auto writer = a.writer<msg::JointState>();
  writer.publish(msg::JointState{});
  int seen = 0;
  auto reader = b.reader<msg::JointState>([&](const msg::JointState&) { ++seen; });
  b.poll();
  EXPECT_EQ(seen, 0);
}

TEST(InprocTransport, DestroyedWriterIsReportedAsLivelinessLost) {
  auto bus = transport::make_bus();
  InprocTransport b(bus, "b");
  std::vector<transport::StatusKind> kinds;
  auto reader = b.reader<msg::Heartbeat>([](const msg::Heartbeat&) {},
                                          [&](const transport::ReaderStatus& s) { kinds.push_back(s.kind); });
  {
    InprocTransport a(bus, "a");
    auto writer = a.writer<msg::Heartbeat>();
    EXPECT_EQ(reader.alive_writers(), 1);
  }
  EXPECT_EQ(reader.alive_writers(), 0);
  b.poll();
  ASSERT_EQ(kinds.size(), 2u);
  EXPECT_EQ(kinds[0], transport::StatusKind::LivelinessRegained);
  EXPECT_EQ(kinds[1], transport::StatusKind::LivelinessLost);
}

TEST(InprocTransport, TopicTableNamesAreStableAndFindable) {
  EXPECT_EQ(transport::topic_info(transport::Topic::JointState).name, "heed/JointState");
  EXPECT_EQ(transport::find_topic("JointState"), transport::Topic::JointState);
  EXPECT_EQ(transport::find_topic("heed/AttentionState"), transport::Topic::AttentionState);
  EXPECT_FALSE(transport::find_topic("NoSuchTopic").has_value());
  for (int i = 0; i < transport::kTopicCount; ++i)
    EXPECT_EQ(static_cast<int>(transport::all_topics()[i].id), i) << "table order must match the enum";
}

TEST(InprocTransport, ImmediateReaderIsCalledInPublishAndMayPublishInTurn) {
  auto bus = transport::make_bus();
  InprocTransport a(bus, "a"), b(bus, "b");
  auto replies = b.writer<msg::JointCommand>();
  std::vector<std::int64_t> seen;
  transport::QosOverride immediate;
  immediate.immediate = true;
  auto reader = b.reader<msg::JointState>(
      [&](const msg::JointState& s) {
        seen.push_back(s.stamp_ns);
        msg::JointCommand c;
        c.stamp_ns = s.stamp_ns;
        replies.publish(c);  // no deadlock: called after the bus is unlocked
      },
      {}, immediate);
  std::vector<std::int64_t> answered;
  auto answers = a.reader<msg::JointCommand>([&](const msg::JointCommand& c) { answered.push_back(c.stamp_ns); });
  auto writer = a.writer<msg::JointState>();
  msg::JointState s;
  s.stamp_ns = 7;
  writer.publish(s);
  EXPECT_EQ(seen, (std::vector<std::int64_t>{7})) << "delivered in publish(), before any poll";
  EXPECT_EQ(b.poll(), 0) << "nothing queued for the immediate reader";
  EXPECT_EQ(a.poll(), 1);
  EXPECT_EQ(answered, (std::vector<std::int64_t>{7}));
}
