// SPDX-License-Identifier: LGPL-2.1-or-later
// The delivery loop's planned arrivals and report matching (control/delivery_tracker.h).
#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>
#include <limits>

#include "control/delivery_tracker.h"
#include "control/rate_clamp.h"

using namespace balance;

TEST(DeliveryTracker, PlannedArrivalAddsTheParts) {
  // 20 ms after the request, 5 ms encode, 10 ms latency, 100 kB at 1 MB/s.
  EXPECT_DOUBLE_EQ(DeliveryTracker::planned_arrival(0.020, 0.005, 0.010, 1e6, 1e5), 0.135);
}

TEST(DeliveryTracker, PlannedArrivalGuardsTheLink) {
  const double inf = std::numeric_limits<double>::infinity();
  // No usable bandwidth counts as an unlimited link, a negative or broken latency as none.
  for (double bw : std::initializer_list<double>{0.0, -5.0, NAN, inf})
    EXPECT_DOUBLE_EQ(DeliveryTracker::planned_arrival(0.02, 0.005, 0.01, bw, 1e5),
                     0.035 + 1e5 / kUnlimitedBandwidth_Bps)
        << bw;
  for (double lat : std::initializer_list<double>{-1.0, NAN, inf})
    EXPECT_DOUBLE_EQ(DeliveryTracker::planned_arrival(0.02, 0.005, lat, 1e6, 0.0), 0.025);
  EXPECT_DOUBLE_EQ(DeliveryTracker::planned_arrival(0.0, 0.0, 0.0, 1e6, 0.0), 0.0);
}

TEST(DeliveryTracker, EmptyAnswersNothing) {
  DeliveryTracker t;
  EXPECT_TRUE(std::isnan(t.last_miss()));
  EXPECT_FALSE(t.take_report(7, 0.1).has_value());
  EXPECT_FALSE(t.take_report(0, 0.1).has_value());
  EXPECT_TRUE(std::isnan(t.last_miss()));
}

TEST(DeliveryTracker, AReportIsItsMissAgainstThePlanOnce) {
  DeliveryTracker t;
  t.plan(0x11, 0.100);
  t.plan(0x12, 0.120, {2e6, 30000});
  PlannedLink link;
  const auto miss = t.take_report(0x12, 0.125, &link);
  ASSERT_TRUE(miss.has_value());
  EXPECT_NEAR(*miss, 0.005, 1e-12);
  EXPECT_EQ(2e6, link.bandwidth_Bps);  // the plan's transfer term, to plan it again with
  EXPECT_EQ(30000, link.bytes);
  EXPECT_NEAR(t.last_miss(), 0.005, 1e-12);
  // The client repeats its newest report until a newer frame arrives.
  EXPECT_FALSE(t.take_report(0x12, 0.125).has_value());
  // An early frame: a negative miss.
  const auto early = t.take_report(0x11, 0.090, &link);
  ASSERT_TRUE(early.has_value());
  EXPECT_NEAR(*early, -0.010, 1e-12);
  EXPECT_TRUE(std::isnan(link.bandwidth_Bps) && std::isnan(link.bytes));  // planned without one
}

TEST(DeliveryTracker, TagZeroIsNoRequest) {
  DeliveryTracker t;
  t.plan(0, 0.1);
  EXPECT_FALSE(t.take_report(0, 0.1).has_value());
  EXPECT_TRUE(std::isnan(t.last_miss()));
}

TEST(DeliveryTracker, AnUnknownTagIsTakenButAnswersNothing) {
  DeliveryTracker t;
  t.plan(5, 0.1);
  EXPECT_FALSE(t.take_report(6, 0.2).has_value());
  EXPECT_TRUE(std::isnan(t.last_miss()));
  // Planned after its report came: that report was taken already.
  t.plan(6, 0.1);
  EXPECT_FALSE(t.take_report(6, 0.2).has_value());
}

TEST(DeliveryTracker, KeepsTheLastPlansOnly) {
  DeliveryTracker t;
  const uint64_t n = DeliveryTracker::kCapacity;
  for (uint64_t tag = 1; tag <= n + 1; ++tag) t.plan(tag, 0.01 * static_cast<double>(tag));
  EXPECT_FALSE(t.take_report(1, 1.0).has_value());  // pushed out by the 17th
  for (uint64_t tag = 2; tag <= n + 1; ++tag) {
    const auto miss = t.take_report(tag, 1.0);
    ASSERT_TRUE(miss.has_value()) << tag;
    EXPECT_NEAR(*miss, 1.0 - 0.01 * static_cast<double>(tag), 1e-12);
  }
}

TEST(DeliveryTracker, NonFiniteMeasurementsPassThrough) {
  DeliveryTracker t;
  t.plan(3, 0.1);
  const auto miss = t.take_report(3, NAN);
  ASSERT_TRUE(miss.has_value());
  EXPECT_TRUE(std::isnan(*miss));
}
