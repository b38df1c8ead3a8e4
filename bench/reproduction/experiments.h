// Experiment definitions of Lee, Zhang & Hogan 2021 ("Results"): the scalar
// system eq. (14) behind Figs. 1-2 and the double inverted pendulum (DIP)
// behind Figs. 4-5, with the error metrics eqs. (19)-(20). Each experiment is
// a grid of cells x Monte-Carlo iterations; iteration i of cell c uses seed
// IterationSeed(seed, c, i), so results do not depend on the thread count.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace balance::reproduction {

// ---------------------------------------------------------------- scalar ---

/// Closed-loop estimators: the paper's OLS eq. (21) and CR(m) eq. (9), and
/// two beyond it (core/identification): two-step GMM over the lag equations
/// and maximum likelihood by EM with a Kalman smoother.
enum class ClosedLoopEstimator { kOls, kCr, kGmm, kMl };

/// Estimator applied to scalar trials: OLS eq. (21) or CR(m) eq. (9) by
/// default; `estimator` selects GMM (m lag equations) or ML (CR(m) start).
struct ScalarMethod {
  std::string name;  // "OLS", "CR(1)", ...
  int m = 0;         // 0 = OLS (with kCr)
  ClosedLoopEstimator estimator = ClosedLoopEstimator::kCr;
};

/// Fig. 1: x_{t+1} = a x_t + w_t, z_t = x_t + v_t (g = h = 1, eq. 14),
/// sigma_w = 1 and sigma_v = sigma_r.
struct ScalarSweepConfig {
  std::vector<double> a_values;    // default: -0.9, -0.8, ..., 0.9
  std::vector<double> sigma_r = {0.0, 0.5, 1.0, 2.0};
  std::vector<ScalarMethod> methods = {{"OLS", 0}, {"CR(1)", 1}, {"CR(10)", 10}};
  int n_trials = 5;
  int samples = 3000;
  int iterations = 100;
  uint64_t seed = 20210322;  // publication date of the paper
  int threads = 0;           // 0 = hardware concurrency
};

/// Mean and SD over iterations of the signed error a_hat - a (Fig. 1) and of
/// the absolute error |a_hat - a| (Fig. 2).
struct ScalarCellResult {
  double a = 0, sigma_r = 0;
  int n_trials = 0;
  std::string method;
  int m = 0;
  double mean_error = 0, sd_error = 0;
  double mean_abs_error = 0, sd_abs_error = 0;
  int iterations = 0;
  /// Iterations whose estimator threw (not in the means; only the iterative
  /// estimators can, e.g. EM from an unstable start).
  int failures = 0;
};

/// The a grid of Fig. 1: "a in (-1, 1) with a finite resolution of 0.1".
std::vector<double> Figure1AValues();

/// Runs every (sigma_r, a) cell; within a cell all methods see the same
/// simulated trials, as in the paper's comparison.
std::vector<ScalarCellResult> RunScalarSweep(const ScalarSweepConfig& config);

/// Fig. 2: sigma_w = sigma_v = 1; A) n_T = 5, m varied; B) m = 5, n_T varied.
struct HyperparameterConfig {
  std::vector<double> a_values;  // default: Figure1AValues()
  std::vector<int> m_values = {1, 2, 5, 10, 20};
  std::vector<int> n_trials_values = {1, 2, 5, 10, 20};
  int fixed_n_trials = 5;  // panel A
  int fixed_m = 5;         // panel B
  int samples = 3000;
  int iterations = 100;
  uint64_t seed = 20210303;  // acceptance date
  int threads = 0;
};

struct HyperparameterResult {
  std::vector<ScalarCellResult> m_sweep;         // panel A
  std::vector<ScalarCellResult> n_trials_sweep;  // panel B
};

HyperparameterResult RunHyperparameterSweep(const HyperparameterConfig& config);

// ------------------------------------------------------------------- DIP ---

/// The two LQR designs of "Stabilizing controller": Q = I4 and
/// R = diag(5, 1/5) (case 1) or R = 1e6 diag(0.3, 10/3) (case 2).
enum class LqrCase { kCase1 = 1, kCase2 = 2 };
const char* ToString(LqrCase c);
Eigen::Matrix2d LqrInputWeight(LqrCase c);

/// Ground truth of one case in continuous time (Table 1 DIP linearised at
/// upright, App. 3): open loop A_c, B_c, LQR gain K_x and A_cl = A_c - B_c K_x.
struct DipTruth {
  LqrCase lqr_case = LqrCase::kCase1;
  Eigen::MatrixXd a_open, b, k, a_closed;
};
DipTruth MakeDipTruth(LqrCase c);

/// Relative spectral-norm error ||truth - estimate||_2 / ||truth||_2, the
/// metric of eqs. (19) and (20) (control::RelativeSpectralError).
double RelativeSpectralError(const Eigen::Ref<const Eigen::MatrixXd>& truth,
                             const Eigen::Ref<const Eigen::MatrixXd>& estimate);

/// e_A and e_K (eqs. 19-20, as fractions, not percent) of a discrete-time
/// estimate a_discrete of the closed loop sampled at dt: App. 4 converts it
/// to continuous time, the first two rows are replaced by [0 I] as the paper
/// does, and K_x is recovered with eq. (13).
struct DipErrors {
  double e_a = 0, e_k = 0;
};
DipErrors EvaluateDipEstimate(const Eigen::Ref<const Eigen::MatrixXd>& a_discrete,
                              const DipTruth& truth, double dt);

/// Figs. 4-5 grid (Table 2): sigma_e x sigma_v, sigma_eta fixed.
struct DipGridConfig {
  LqrCase lqr_case = LqrCase::kCase1;
  std::vector<double> sigma_e = {0.01, 0.02, 0.03};
  std::vector<double> sigma_v = {0.001, 0.002, 0.003, 0.004, 0.005};
  double sigma_eta = 0.01;
  int n_trials = 5;
  int samples = 9000;  // 90 s at 100 Hz
  double dt = 0.01;
  int m = 10;          // CR(m); the paper's recommended default
  int iterations = 10;
  uint64_t seed = 54;  // article number, J NeuroEng Rehabil 18:54
  int threads = 0;
};

struct DipCellResult {
  double sigma_e = 0, sigma_v = 0;
  int iterations = 0;
  // Fractions (0.405 = 40.5 %), mean and SD over iterations.
  double ols_e_a_mean = 0, ols_e_a_sd = 0, ols_e_k_mean = 0, ols_e_k_sd = 0;
  double cr_e_a_mean = 0, cr_e_a_sd = 0, cr_e_k_mean = 0, cr_e_k_sd = 0;
  // Per-iteration values (fractions), in iteration order.
  std::vector<double> ols_e_a, ols_e_k, cr_e_a, cr_e_k;
};

/// Runs the requested cells; an empty `cells` list means the whole grid in
/// row-major order (sigma_e outer, sigma_v inner). Cell index c of the full
/// grid always uses the same seeds, so a subset reproduces the grid's values.
std::vector<DipCellResult> RunDipGrid(const DipGridConfig& config,
                                      const std::vector<int>& cells = {});

/// Index of (sigma_e[i], sigma_v[j]) in the full grid.
inline int DipCellIndex(const DipGridConfig& config, int i_sigma_e, int j_sigma_v) {
  return i_sigma_e * static_cast<int>(config.sigma_v.size()) + j_sigma_v;
}

/// Mean and SD over every iteration of every cell ("for all conditions"),
/// plus the largest cell mean of OLS e_K ("reached about 150 %").
struct GridSummary {
  double ols_e_a_mean = 0, ols_e_k_mean = 0, ols_e_k_max_cell = 0;
  double cr_e_a_mean = 0, cr_e_a_sd = 0, cr_e_k_mean = 0, cr_e_k_sd = 0;
};
GridSummary Summarize(const std::vector<DipCellResult>& cells);

// ---------------------------------------------------------------- helpers --

/// Mean and sample SD (n - 1); SD is 0 for fewer than two values.
void MeanAndSd(const std::vector<double>& values, double* mean, double* sd);

}  // namespace balance::reproduction
