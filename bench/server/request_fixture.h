// The benchmark request: 5 trials x 9000 samples x 4 channels
// of a stable 4-state AR(1) process, fixed seed.
#pragma once

#include <random>

#include <Eigen/Core>

#include "balance/v1/balance.pb.h"

namespace balance::bench {

inline balance::v1::IdentifySystemRequest IssueFiveRequest(uint32_t seed = 1) {
  Eigen::MatrixXd A(4, 4);
  A << 0.99, 0.01, 0.01, 0, 0, 0.98, 0, 0.01, -0.02, 0, 0.97, 0, 0, -0.01, 0, 0.96;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 0.01);
  balance::v1::IdentifySystemRequest r;
  auto* rec = r.mutable_recording();
  rec->set_channel_count(4);
  rec->set_sample_period_s(0.01);
  for (const char* n : {"q1", "q2", "dq1", "dq2"}) rec->add_channel_names(n);
  for (const char* u : {"rad", "rad", "rad/s", "rad/s"}) rec->add_channel_units(u);
  for (int i = 0; i < 5; ++i) {
    auto* data = rec->add_trials()->mutable_data();
    data->Reserve(9000 * 4);
    Eigen::Vector4d x = Eigen::Vector4d::Zero();
    for (int t = 0; t < 9000; ++t) {
      Eigen::Vector4d w(normal(rng), normal(rng), normal(rng), normal(rng));
      x = A * x + w;
      for (int k = 0; k < 4; ++k) data->Add(x(k));
    }
  }
  r.set_max_lag(10);
  return r;
}

}  // namespace balance::bench
