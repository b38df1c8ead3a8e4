#include "bench/reproduction/core_bridge.h"

#include <stdexcept>

#include "core/control/controller_gain.h"
#include "core/control/dip_model.h"
#include "core/control/dip_simulator.h"
#include "core/control/discretization.h"
#include "core/control/lqr.h"
#include "core/control/scalar_simulator.h"
#include "core/identification/estimators.h"
#include "core/identification/gmm_estimator.h"
#include "core/identification/ml_estimator.h"
#include "core/identification/trials.h"

namespace balance::reproduction {

std::vector<Eigen::MatrixXd> SimulateScalarTrials(double a, double sigma_w, double sigma_v,
                                                  int n_trials, int samples, uint64_t seed) {
  control::ScalarSimulationOptions options;  // g = h = 1 as in Fig. 1
  options.a = a;
  options.sigma_w = sigma_w;
  options.sigma_v = sigma_v;
  options.num_trials = n_trials;
  options.num_samples = samples;
  // x[0] = 0 (the paper does not state its initial condition); for |a| <= 0.9
  // the transient decays within ~50 of the 3000 samples.
  options.initial_condition = control::InitialCondition::kZero;
  options.seed = seed;
  return control::SimulateScalarSystem(options);
}

std::vector<Eigen::MatrixXd> SimulateDipTrials(const DipTruth& truth, double sigma_e,
                                               double sigma_eta, double sigma_v, int n_trials,
                                               int samples, double dt, uint64_t seed) {
  control::DipSimulationOptions options;  // nonlinear dynamics, upright at rest
  options.dt = dt;
  options.num_samples = samples;
  options.num_trials = n_trials;
  options.sensory_noise_sd = sigma_e;
  options.motor_noise_sd = sigma_eta;
  options.measurement_noise_sd = sigma_v;
  options.dynamics = control::DipDynamicsModel::kNonlinear;
  options.seed = seed;
  return control::SimulateDip(control::DipParameters::Table1(), truth.k, options);
}

Eigen::MatrixXd EstimateClosedLoop(const std::vector<Eigen::MatrixXd>& trials, double dt, int m) {
  identification::TrialSet data;
  data.trials = trials;
  data.sample_period = dt;
  identification::EstimatorOptions options;
  options.compute_standard_errors = false;  // not used by the figures
  options.remove_mean = true;               // the paper's zero-mean assumption
  if (m == 0) return identification::EstimateOls(data, options).A;  // eq. (21)
  options.m = m;
  return identification::EstimateCr(data, options).A;  // eq. (9)
}

Eigen::MatrixXd EstimateClosedLoopWith(ClosedLoopEstimator estimator,
                                       const std::vector<Eigen::MatrixXd>& trials, double dt,
                                       int lags) {
  switch (estimator) {
    case ClosedLoopEstimator::kOls: return EstimateClosedLoop(trials, dt, 0);
    case ClosedLoopEstimator::kCr: return EstimateClosedLoop(trials, dt, lags);
    case ClosedLoopEstimator::kGmm: {
      identification::TrialSet data;
      data.trials = trials;
      data.sample_period = dt;
      identification::GmmOptions options;
      options.lags = lags;
      options.compute_standard_errors = false;
      return identification::EstimateGmm(data, options).A;
    }
    case ClosedLoopEstimator::kMl: {
      identification::TrialSet data;
      data.trials = trials;
      data.sample_period = dt;
      identification::MlOptions options;
      const bool positions_then_velocities = trials.front().cols() % 2 == 0;
      options.structure = positions_then_velocities
                              ? identification::MlStructure::kSemiImplicitEuler
                              : identification::MlStructure::kGeneral;
      options.start_lags = lags;
      options.compute_standard_errors = false;
      return identification::EstimateMl(data, options).A;
    }
  }
  throw std::invalid_argument("EstimateClosedLoopWith: unknown estimator");
}

DipTruth MakeDipTruth(LqrCase c) {
  DipTruth t;
  t.lqr_case = c;
  const control::LinearModel open = control::LinearizeDipUpright(control::DipParameters::Table1());
  const control::LqrWeights w = control::LeePaperLqrWeights(static_cast<int>(c));
  t.a_open = open.A;
  t.b = open.B;
  t.k = control::SolveContinuousLqr(open.A, open.B, w.Q, w.R).K;
  t.a_closed = open.A - open.B * t.k;
  return t;
}

Eigen::Matrix2d LqrInputWeight(LqrCase c) {
  return control::LeePaperLqrWeights(static_cast<int>(c)).R;
}

double RelativeSpectralError(const Eigen::Ref<const Eigen::MatrixXd>& truth,
                             const Eigen::Ref<const Eigen::MatrixXd>& estimate) {
  return control::RelativeSpectralError(truth, estimate);
}

ContinuousEstimate ToContinuousClosedLoop(const DipTruth& truth,
                                          const Eigen::Ref<const Eigen::MatrixXd>& a_discrete,
                                          double dt) {
  const control::ContinuousGainEstimate e = control::EstimateContinuousGainFromDiscrete(
      control::LinearModel{truth.a_open, truth.b}, a_discrete, dt,
      control::DiscretizationMethod::kSemiImplicitEuler);
  return {e.A_cl, e.K};
}

}  // namespace balance::reproduction
