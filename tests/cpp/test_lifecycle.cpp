// pedtrack/runtime/lifecycle.hpp alone: the existence rules (JIPDA) and the hit/miss rules (GNN),
// each checked against the rule as the config documents it, over a grid of track states.
#include <gtest/gtest.h>

#include <cmath>

#include "pedtrack/runtime/lifecycle.hpp"

using namespace pedtrack;

TEST(Lifecycle, JipdaConfirmsAndDeletesByExistenceOnly) {
  TrackerConfig c;
  c.existence.w_confirm = 0.8;
  c.existence.w_delete = 0.05;
  c.existence.p_survival = 0.9;
  c.jipda.birth_threshold = 0.6;
  const auto rules = LifecycleRules::from_config(c);
  for (const double r : {0.0, 0.04, 0.05, 0.5, 0.8, 0.81, 1.0}) {
    for (const int misses : {0, 1, 100, 100000}) {
      Track t;
      t.existence = r;
      t.misses = misses;
      t.hits = 1000;
      rules.confirm(t);
      EXPECT_EQ(t.confirmed, r > 0.8) << r;
      EXPECT_EQ(rules.should_delete(t), r < 0.05) << r << " " << misses;
    }
  }
  Track t;
  t.existence = 0.5;
  rules.predict(t);
  EXPECT_DOUBLE_EQ(t.existence, 0.45);
  EXPECT_FALSE(rules.should_birth(0.6));
  EXPECT_TRUE(rules.should_birth(0.61));
}

TEST(Lifecycle, ConfirmationIsSticky) {
  TrackerConfig c;
  const auto rules = LifecycleRules::from_config(c);
  Track t;
  t.existence = 0.99;
  rules.confirm(t);
  ASSERT_TRUE(t.confirmed);
  t.existence = 0.1;
  rules.confirm(t);
  EXPECT_TRUE(t.confirmed);
}

TEST(Lifecycle, GnnConfirmsByHitsAndDeletesByMisses) {
  TrackerConfig c;
  c.method = Method::kGnn;
  c.gnn.confirm_hits = 3;
  c.gnn.max_misses = 5;
  c.gnn.tentative_max_misses = 2;
  const auto rules = LifecycleRules::from_config(c);
  Track born;
  rules.initiate(born);
  EXPECT_TRUE(std::isnan(born.existence));
  EXPECT_EQ(born.hits, 1);
  EXPECT_FALSE(born.confirmed);
  for (int hits = 0; hits < 6; ++hits) {
    for (int misses = 0; misses < 8; ++misses) {
      for (const bool confirmed : {false, true}) {
        Track t;
        t.existence = born.existence;
        t.hits = hits;
        t.misses = misses;
        t.confirmed = confirmed;
        const bool deleted = rules.should_delete(t);
        EXPECT_EQ(deleted, misses >= (confirmed ? 5 : 2)) << hits << " " << misses;
        rules.confirm(t);
        EXPECT_EQ(t.confirmed, confirmed || hits >= 3);
      }
    }
  }
  // Existence is not modelled: prediction keeps it NaN.
  rules.predict(born);
  EXPECT_TRUE(std::isnan(born.existence));
  // A GNN measurement is unassigned (1) or assigned (0).
  EXPECT_TRUE(rules.should_birth(1.0));
  EXPECT_FALSE(rules.should_birth(0.0));
}

TEST(Lifecycle, RecordCountsHitsAndConsecutiveMisses) {
  Track t;
  LifecycleRules::record(t, false);
  LifecycleRules::record(t, false);
  EXPECT_EQ(t.misses, 2);
  LifecycleRules::record(t, true);
  EXPECT_EQ(t.hits, 1);
  EXPECT_EQ(t.misses, 0);
}

TEST(Lifecycle, NewbornConfirmedWhenInitialExistenceExceedsTheThreshold) {
  TrackerConfig c;
  c.existence.w_init = 0.9;
  c.existence.w_confirm = 0.85;
  Track t;
  LifecycleRules::from_config(c).initiate(t);
  EXPECT_DOUBLE_EQ(t.existence, 0.9);
  EXPECT_TRUE(t.confirmed);
  c.method = Method::kGnn;
  c.gnn.confirm_hits = 1;
  Track g;
  LifecycleRules::from_config(c).initiate(g);
  EXPECT_TRUE(g.confirmed);
}
