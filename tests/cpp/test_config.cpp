#include <gtest/gtest.h>

#include <limits>

#include "eigen_matchers.hpp"
#include "pedtrack/config.hpp"

using namespace pedtrack;

TEST(Config, DefaultsAreThePapersValues) {
  const KinematicConfig k;
  EXPECT_EQ(k.sigma_q, 0.836);
  EXPECT_EQ(k.sigma_r, 0.141);
  const ExistenceConfig e;
  EXPECT_EQ(e.p_survival, 0.999);
  EXPECT_EQ(e.w_init, 0.65);
  EXPECT_EQ(e.w_confirm, 0.85);
  EXPECT_EQ(e.w_delete, 0.003);
  const JipdaConfig j;
  EXPECT_EQ(j.p_detect, 0.99);
  EXPECT_EQ(j.p_gate, 0.99);
  EXPECT_EQ(j.clutter_count, 15.0);
  EXPECT_EQ(j.birth_threshold, 0.7);
  EXPECT_EQ(DetectionConfig{}.score_threshold, 0.95);
  EXPECT_NO_THROW(k.validate());
  EXPECT_NO_THROW(e.validate());
  EXPECT_NO_THROW(j.validate());
  EXPECT_NO_THROW(DetectionConfig{}.validate());
}

TEST(Config, MessagesNameFieldAndValue) {
  JipdaConfig j;
  j.p_detect = 1.5;
  EXPECT_THROW_MSG(j.validate(), InvalidArgument, "p_detect must be in (0, 1], got 1.5");
  j = JipdaConfig{};
  j.p_gate = 1.0;
  EXPECT_THROW_MSG(j.validate(), InvalidArgument, "p_gate must be in (0, 1), got 1");
  j = JipdaConfig{};
  j.clutter_count = -2.0;
  EXPECT_THROW_MSG(j.validate(), InvalidArgument,
                   "clutter_count must be positive and finite, got -2");
  KinematicConfig k;
  k.sigma_q = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW_MSG(k.validate(), InvalidArgument, "sigma_q must be positive and finite, got nan");
  ExistenceConfig e;
  e.w_delete = 0.9;
  EXPECT_THROW_MSG(e.validate(), InvalidArgument,
                   "w_delete must be below w_confirm, got w_delete = 0.9 and w_confirm = 0.85");
  DetectionConfig d;
  d.score_threshold = std::numeric_limits<double>::infinity();
  EXPECT_THROW_MSG(d.validate(), InvalidArgument, "score_threshold must be a number below +inf (-inf keeps every detection), got inf");
}

TEST(Config, TheDefaultLearnsTheDetectorOnTheTunedMotionModel) {
  const TrackerConfig d = TrackerConfig::image_plane();
  const TrackerConfig tuned = TrackerConfig::mot15_frcnn();
  EXPECT_NO_THROW(d.validate());
  EXPECT_TRUE(d.learning.score_evidence && d.learning.learn_rates);
  EXPECT_FALSE(tuned.learning.score_evidence || tuned.learning.learn_rates);
  EXPECT_EQ(d.detection.score_threshold, -std::numeric_limits<double>::infinity());
  EXPECT_EQ(d.kinematic.sigma_q, tuned.kinematic.sigma_q);
  EXPECT_EQ(d.kinematic.sigma_r, tuned.kinematic.sigma_r);
  EXPECT_EQ(d.measurement.anchor, tuned.measurement.anchor);
  EXPECT_EQ(d.size.sigma_q, tuned.size.sigma_q);
  EXPECT_FALSE(TrackerConfig{}.learning.score_evidence);  // the paper's configuration
}

TEST(Config, TunedPresetsAreValidAndShareTheMotionModel) {
  const TrackerConfig image = TrackerConfig::mot15_frcnn();
  const TrackerConfig acf = TrackerConfig::mot15_acf();
  EXPECT_NO_THROW(image.validate());
  EXPECT_NO_THROW(acf.validate());
  for (const TrackerConfig* c : {&image, &acf}) {
    EXPECT_EQ(c->measurement.noise_scale, NoiseScale::kBoxHeight);
    EXPECT_EQ(c->measurement.anchor, Anchor::kFoot);
  }
  // Only detector-dependent fields differ: the motion, measurement and size models are shared.
  EXPECT_EQ(acf.kinematic.sigma_q, image.kinematic.sigma_q);
  EXPECT_EQ(acf.kinematic.sigma_r, image.kinematic.sigma_r);
  EXPECT_EQ(acf.measurement.noise_x_ratio, image.measurement.noise_x_ratio);
  EXPECT_EQ(acf.size.sigma_q, image.size.sigma_q);
  EXPECT_EQ(acf.birth.velocity_sigma, image.birth.velocity_sigma);
  EXPECT_EQ(acf.report.min_existence, image.report.min_existence);
  // Faster R-CNN scores are probabilities; ACF scores are not (the threshold is above 1).
  EXPECT_LT(image.detection.score_threshold, 1.0);
  EXPECT_GT(acf.detection.score_threshold, 1.0);
}
