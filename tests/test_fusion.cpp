// The Kalman filter and the Shepard spread of the fusion, against closed forms.
#include <gtest/gtest.h>

#include "pavedem/fusion/kalman.hpp"
#include "pavedem/sensors/sensors.hpp"

using namespace pavedem;
using namespace pavedem::fusion;

TEST(FusionKalman, TransitionAndInputMatrices) {
  const double T = 0.0625;  // 16 Hz
  const Mat6 A = transition(T);
  const auto B = input_matrix(T);
  Vec6 x;
  x << 1, 2, 3, 4, 5, 6;
  const Vec6 y = A * x + B * Vec3(1, 0, -2);
  for (int a = 0; a < 3; ++a) {
    const double u = a == 0 ? 1.0 : (a == 1 ? 0.0 : -2.0);
    EXPECT_DOUBLE_EQ(y[a], x[a] + T * x[a + 3] + 0.5 * T * T * u);  // theta + T omega + T^2/2 omegadot
    EXPECT_DOUBLE_EQ(y[a + 3], x[a + 3] + T * u);
  }
}

TEST(FusionKalman, StaticStateIsTheRunningWeightedMean) {
  // T = 0 (A = I), Q = 0, R = r I, P0 = I: after k measurements P = 1 / (1 + k / r) and x is the mean of the prior 0
  // (weight r) and the measurements (weight 1 each).
  const double r = 4.0;
  RotationKalman kf(0.0, Mat6::Zero(), r * Mat6::Identity());
  const double z[] = {1.0, 3.0, 2.0, 2.5, 1.5};
  double sum = 0.0;
  for (int k = 1; k <= 5; ++k) {
    kf.predict(Vec3::Zero());
    Vec6 m = Vec6::Constant(z[k - 1]);
    kf.update(m);
    sum += z[k - 1];
    EXPECT_NEAR(kf.covariance()(0, 0), 1.0 / (1.0 + k / r), 1e-12) << k;
    EXPECT_NEAR(kf.state()[2], sum / (r + k), 1e-12) << k;
    EXPECT_NEAR(kf.covariance()(0, 1), 0.0, 1e-15);
  }
}

TEST(FusionKalman, GainLimits) {
  Vec6 model = Vec6::Constant(1.0), lab = Vec6::Constant(3.0);
  RotationKalman exact(0.1, Mat6::Zero(), 1e-12 * Mat6::Identity());
  exact.predict_from(model);
  exact.update(lab);
  EXPECT_NEAR((exact.state() - lab).norm(), 0.0, 1e-9);  // a perfect sensor wins
  RotationKalman blind(0.1, Mat6::Zero(), 1e12 * Mat6::Identity());
  blind.predict_from(model);
  blind.update(lab);
  EXPECT_NEAR((blind.state() - model).norm(), 0.0, 1e-9);  // a useless sensor is ignored
  EXPECT_NEAR((blind.innovation() - Vec6::Constant(2.0)).norm(), 0.0, 1e-15);
}

TEST(FusionKalman, PredictedCovarianceAndGainMatchTheFormulas) {
  const double T = 0.05;
  Mat6 Q = 0.01 * Mat6::Identity(), R = 0.2 * Mat6::Identity();
  R(0, 3) = R(3, 0) = 0.05;  // theta-omega covariance of axis x
  RotationKalman kf(T, Q, R);
  kf.predict_from(Vec6::Zero());
  Vec6 z;
  z << 1, -1, 0.5, 0.2, 0, -0.3;
  kf.update(z);
  const Mat6 A = transition(T);
  const Mat6 Pm = A * A.transpose() + Q;
  const Mat6 K = Pm * (Pm + R).inverse();
  EXPECT_LT((kf.gain() - K).norm(), 1e-12);
  EXPECT_LT((kf.state() - K * z).norm(), 1e-12);
  EXPECT_LT((kf.covariance() - (Mat6::Identity() - K) * Pm).norm(), 1e-12);
}

TEST(FusionShepard, WeightsAndCutoff) {
  const std::vector<Vec3> s = {Vec3(0, 0, 0), Vec3(3, 0, 0)};
  auto w = shepard_weights(s, Vec3(1, 0, 0), 2.0);  // d = 1 and 2: 1 and 1/4, normalised 0.8 and 0.2
  EXPECT_NEAR(w[0], 0.8, 1e-12);
  EXPECT_NEAR(w[1], 0.2, 1e-12);
  w = shepard_weights(s, Vec3(1.5, 2, 0), 2.0);  // equidistant
  EXPECT_NEAR(w[0], 0.5, 1e-12);
  w = shepard_weights(s, Vec3(3, 0, 0), 2.0);  // on a source
  EXPECT_EQ(w[0], 0.0);
  EXPECT_EQ(w[1], 1.0);
  w = shepard_weights(s, Vec3(1, 0, 0), 2.0, 1.5);  // only the first within 1.5
  EXPECT_EQ(w[0], 1.0);
  EXPECT_EQ(w[1], 0.0);
  w = shepard_weights(s, Vec3(10, 10, 0), 2.0, 1.5);  // none within reach: no correction
  EXPECT_EQ(w[0] + w[1], 0.0);
  const Vec6 v = shepard_spread(s, {Vec6::Constant(1.0), Vec6::Constant(6.0)}, Vec3(1, 0, 0), 2.0);
  EXPECT_NEAR(v[4], 0.8 * 1.0 + 0.2 * 6.0, 1e-12);
}

TEST(FusionAngles, OrientationFromAnglesInvertsTheSensorConvention) {
  // Accumulated angles past 180 degrees survive the round trip when unwrapped near the previous reading.
  const Quat q0 = Quat(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()));
  const Vec3 a(3.5, -0.4, -4.0);  // rad: roll and yaw beyond pi
  const Quat q = orientation_from_angles(q0, a);
  const Vec3 back = accumulated_angles(q0, q, a + Vec3(0.1, -0.05, 0.1));
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(back[k], a[k], 1e-12) << k;
  // R = Rz Ry Rx: a pure roll is a turn about the reference frame's x axis.
  const Quat roll = orientation_from_angles(Quat::Identity(), Vec3(0.3, 0, 0));
  EXPECT_NEAR((roll * Vec3::UnitY() - Vec3(0, std::cos(0.3), std::sin(0.3))).norm(), 0.0, 1e-15);
}
