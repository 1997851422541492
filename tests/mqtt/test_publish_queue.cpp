// The bridge's bounded queue: state is never dropped, the oldest samples go first, counted.
#include <gtest/gtest.h>

#include "publish_queue.hpp"

namespace accelcal::mqtt {
namespace {

OutMessage samples(int i, std::size_t n) {
  return {"b/samples", std::to_string(i), 1, false, n};
}

TEST(PublishQueue, DropsTheOldestSamplesAndCountsThem) {
  PublishQueue q(3);
  for (int i = 0; i < 10; ++i)
    q.push_samples(samples(i, 100));
  EXPECT_EQ(q.sample_messages(), 3u);
  EXPECT_EQ(q.counters().sample_messages_dropped, 7u);
  EXPECT_EQ(q.counters().samples_dropped, 700u);
  EXPECT_EQ(q.front()->payload, "7");  // the newest three remain, oldest first
}

TEST(PublishQueue, StateGoesFirstAndRetainedTopicsKeepTheLatest) {
  PublishQueue q(2);
  q.push_samples(samples(1, 10));
  q.push_retained({"b/status", "s1", 1, true, 0});
  q.push_event({"b/event", "e1", 1, false, 0});
  q.push_retained({"b/status", "s2", 1, true, 0});
  for (int i = 0; i < 100; ++i)
    q.push_samples(samples(i, 10));
  std::vector<std::string> order;
  while (const OutMessage* m = q.front()) {
    order.push_back(m->payload);
    q.pop_front();
  }
  ASSERT_EQ(order.size(), 4u);
  EXPECT_EQ(order[0], "s2");  // replaced in place: the broker keeps only the latest anyway
  EXPECT_EQ(order[1], "e1");
  EXPECT_EQ(order[2], "98");
  EXPECT_EQ(order[3], "99");
  EXPECT_EQ(q.counters().retained_replaced, 1u);
  EXPECT_EQ(q.counters().events_dropped, 0u);
}

TEST(PublishQueue, EventsAreBoundedToo) {
  PublishQueue q(1, 4);
  for (int i = 0; i < 6; ++i)
    q.push_event({"b/event", std::to_string(i), 1, false, 0});
  EXPECT_EQ(q.state_messages(), 4u);
  EXPECT_EQ(q.counters().events_dropped, 2u);
  EXPECT_EQ(q.front()->payload, "2");
}

}  // namespace
}  // namespace accelcal::mqtt

namespace accelcal::mqtt {
namespace {

TEST(PublishQueue, RequeuedMessagesGoFirstAndStaleRetainedOnesAreSkipped) {
  PublishQueue q(10);
  q.push_samples(samples(3, 10));
  q.push_retained({"b/status", "new", 1, true, 0});
  // Sent earlier on a connection that broke, re-queued newest first:
  q.requeue(samples(2, 10));
  q.requeue(samples(1, 10));
  q.requeue({"b/status", "old", 1, true, 0});
  q.requeue({"b/event", "e", 1, false, 0});
  std::vector<std::string> order;
  while (const OutMessage* m = q.front()) {
    order.push_back(m->payload);
    q.pop_front();
  }
  EXPECT_EQ(order, (std::vector<std::string>{"e", "new", "1", "2", "3"}));
}

}  // namespace
}  // namespace accelcal::mqtt
