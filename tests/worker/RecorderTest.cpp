// The recording of an evaluation for its replay (sim/Recorder.hpp): it
// changes nothing in the result, samples at the asked rate from t = 0 to the
// end, ends where the metrics say the torso ended, and sees the feet's
// ground contacts where they are.

#include <gtest/gtest.h>

#include <cmath>

#include "sinew/worker/Simulation.hpp"
#include "worker/Fixtures.hpp"

namespace sinew::worker {
namespace {

class Recording : public ::testing::Test {
 protected:
  void SetUp() override {
    scenario_ = test::chapter6();
    model_ = compile(scenario_);
    genome_ = test::random_genome(scenario_, 5);
  }
  v1::Result record(double rate, v1::Recording& out) const {
    EvaluationOptions options;
    options.recording = &out;
    options.recording_rate = rate;
    return evaluate(*model_, genome_, 7, options);
  }
  v1::ScenarioConfig scenario_;
  std::shared_ptr<const CompiledScenario> model_;
  v1::Genome genome_;
};

TEST_F(Recording, ChangesNothingInTheResult) {
  v1::Recording rec;
  const v1::Result recorded = record(50, rec);
  ASSERT_EQ(recorded.outcome(), v1::OUTCOME_OK) << recorded.error();
  EXPECT_TRUE(test::identical(recorded, evaluate(*model_, genome_, 7)));
  // And twice the same.
  v1::Recording again;
  record(50, again);
  EXPECT_EQ(again.SerializeAsString(), rec.SerializeAsString());
}

TEST_F(Recording, SamplesAtTheRateFromTheStartToTheEnd) {
  const ModelInfo info = describe(*model_);  // 1000 steps of 5 ms, 9 bodies, 16 axes
  v1::Recording rec;
  const v1::Result r = record(50, rec);  // every 4 steps
  ASSERT_EQ(rec.time_size(), 251);
  EXPECT_DOUBLE_EQ(rec.sample_period(), 0.02);
  EXPECT_EQ(rec.time(0), 0.0);
  EXPECT_DOUBLE_EQ(rec.time(1), 0.02);
  EXPECT_DOUBLE_EQ(rec.time(250), 5.0);
  ASSERT_EQ(rec.bodies_size(), info.bodies);
  ASSERT_EQ(rec.joints_size(), info.joints);
  ASSERT_EQ(rec.axes_size(), info.motor_axes);
  EXPECT_EQ(rec.axes(0), rec.joints(0).name() + ".1");
  EXPECT_EQ(rec.poses_size(), 251 * 9 * 7);
  EXPECT_EQ(rec.angles_size(), 251 * 16);
  EXPECT_EQ(rec.ground_size(), 251 * 9);
  EXPECT_EQ(rec.contact_counts_size(), 251);
  EXPECT_FALSE(rec.has_water());
  EXPECT_EQ(rec.flow_size(), 0);
  // The buffers were sized once, before the loop: none grew in it.
  EXPECT_EQ(rec.poses().Capacity(), (1000 / 4 + 2) * 9 * 7);
  EXPECT_EQ(rec.contacts().Capacity(), (1000 / 4 + 2) * 9 * 4 * 3);  // 4: max_contacts

  // The first sample is the robot as built; the last where the metrics say.
  const int torso = static_cast<int>(rec.torso());
  for (int b = 0; b < 9; ++b) {
    const auto& p = rec.bodies(b).position();
    EXPECT_NEAR(rec.poses(b * 7), p.x(), 1e-12) << rec.bodies(b).name();
    EXPECT_NEAR(rec.poses(b * 7 + 2), p.z(), 1e-12) << rec.bodies(b).name();
  }
  const int last = (250 * 9 + torso) * 7;
  EXPECT_EQ(rec.poses(last), metric(r, "final_torso_x"));
  EXPECT_EQ(rec.poses(last + 1), metric(r, "final_torso_y"));
  EXPECT_EQ(rec.poses(last + 2), metric(r, "final_torso_z"));
  for (int k = 0; k < rec.time_size(); k += 50) {
    for (int b = 0; b < 9; ++b) {
      const int o = (k * 9 + b) * 7 + 3;  // a unit quaternion
      double n2 = 0;
      for (int c = 0; c < 4; ++c)
        n2 += rec.poses(o + c) * rec.poses(o + c);
      EXPECT_NEAR(n2, 1.0, 1e-9);
    }
  }

  // 33 Hz is every 6 steps (6.06 rounded): 0, 6, ..., 996 and the end.
  v1::Recording odd;
  record(33, odd);
  ASSERT_EQ(odd.time_size(), 168);
  EXPECT_DOUBLE_EQ(odd.time(166), 4.98);
  EXPECT_DOUBLE_EQ(odd.time(167), 5.0);
  // Faster than the physics: every step.
  v1::Recording all;
  record(1e6, all);
  EXPECT_EQ(all.time_size(), 1001);
}

TEST_F(Recording, SeesTheFeetOnTheGround) {
  v1::Recording rec;
  record(50, rec);
  const int bodies = rec.bodies_size();
  int feet_down = 0;
  std::size_t points = 0;
  for (int k = 0; k < rec.time_size(); ++k) {
    for (int b = 0; b < bodies; ++b) {
      if (rec.ground(k * bodies + b) == 0)
        continue;
      feet_down += rec.bodies(b).touch_sensor() ? 1 : 0;
    }
    points += rec.contact_counts(k);
  }
  EXPECT_EQ(rec.ground(0), 0u);           // t = 0: nothing has collided yet
  EXPECT_GT(feet_down, rec.time_size());  // the feet carry the robot
  ASSERT_EQ(rec.contacts_size(), static_cast<int>(points * 3));
  ASSERT_GT(points, 0u);
  for (int i = 0; i < rec.contacts_size(); i += 3)
    ASSERT_NEAR(rec.contacts(i + 2), 0.0, 0.01) << "a ground contact off the ground";
}

TEST(RecordingInWater, KeepsTheSurfaceAndTheFlow) {
  const auto scenario = test::scenario_from_yaml(
      "scenario: {duration: 0.2, medium: water, water: {depth: 2, flow: {kind: constant, speed: "
      "0.1, from_deg: 90}}}");
  const auto model = compile(scenario);
  v1::Recording rec;
  EvaluationOptions options;
  options.recording = &rec;
  const v1::Result r = evaluate(*model, test::random_genome(scenario, 1), 3, options);
  ASSERT_EQ(r.outcome(), v1::OUTCOME_OK) << r.error();
  ASSERT_TRUE(rec.has_water());
  EXPECT_EQ(rec.water().flow(), "CONSTANT");
  ASSERT_EQ(rec.flow_size(), rec.time_size() * 3);
  // From the left (90 degrees): the water moves towards -y.
  EXPECT_NEAR(rec.flow(0), 0.0, 1e-12);
  EXPECT_NEAR(rec.flow(1), -0.1, 1e-12);
}

}  // namespace
}  // namespace sinew::worker
