// DeriveSwayStates on one two-sensor recording of the paper's size (5
// trials x 9000 samples at 100 Hz, Lee et al. 2021 case 1 simulated by
// core/control, IMUs synthesised with noise, bias and a 15 deg mount)
// against same-run baselines: one pass copying every sample (the floor of
// any per-sample work) and CR(10) on the derived states (what the service
// does next). Also the Prieto sway measures of one 9000 x 2 trial. Run on
// one core:  taskset -c 0 ./bench_imu --benchmark_repetitions=5
// (the two-thread DeriveSwayStates needs both: taskset -c 0,1).
#include <cmath>

#include <benchmark/benchmark.h>

#include "core/control/dip_simulator.h"
#include "core/control/lee_paper_case.h"
#include "core/identification/estimators.h"
#include "core/imu/accelerometer_tilt.h"
#include "core/imu/sway_measures.h"
#include "core/imu/sway_states.h"
#include "core/imu/synthetic_imu.h"

namespace balance::imu {
namespace {

const ImuRecording& Recording() {
  static const ImuRecording rec = [] {
    const control::LeePaperCase paper = control::MakeLeePaperCase(1, 0.01);
    control::DipSimulationOptions o;
    o.measurement_noise_sd = 0.0;
    o.initial_condition = control::InitialCondition::kStationary;
    const std::vector<Eigen::MatrixXd> truth = control::SimulateDip(paper.parameters, paper.lqr.K, o);
    ImuRecording r;
    r.sample_period = 0.01;
    r.hip_height_m = paper.parameters.l1;
    for (std::size_t i = 0; i < truth.size(); ++i) {
      ImuTrial trial;
      for (int segment = 0; segment < 2; ++segment) {
        SyntheticSensorSpec s;
        s.placement = segment == 0 ? SensorPlacement::kShank : SensorPlacement::kTrunk;
        s.segment = segment;
        s.height_on_segment = 0.3;
        s.mounting_pitch_rad = 15.0 * 3.14159265358979323846 / 180.0;
        s.acceleration_noise_sd = 0.02;
        s.angular_rate_noise_sd = 0.005;
        s.angular_rate_bias = Eigen::Vector3d::Constant(0.01);
        s.seed = 10 * i + segment;
        trial.sensors.push_back(SynthesizeImu(truth[i], 0.01, PendulumKind::kDouble, s));
        trial.sensors.back().height_above_joint_m = 0.3;
      }
      r.trials.push_back(std::move(trial));
    }
    return r;
  }();
  return rec;
}

ImuOptions Options() {
  ImuOptions o;
  o.still.fail_if_not_still = false;  // the simulated DIP is not "still"
  return o;
}

void BM_CopyPass(benchmark::State& state) {
  const ImuRecording& rec = Recording();
  for (auto _ : state) {
    double sum = 0.0;
    for (const ImuTrial& t : rec.trials) {
      for (const ImuSensorRecording& s : t.sensors) {
        Eigen::MatrixXd a = s.acceleration, w = s.angular_rate;
        sum += a(a.rows() - 1, 0) + w(w.rows() - 1, 2);
        benchmark::DoNotOptimize(a.data());
        benchmark::DoNotOptimize(w.data());
      }
    }
    benchmark::DoNotOptimize(sum);
  }
}
BENCHMARK(BM_CopyPass)->Unit(benchmark::kMicrosecond);

// The accelerometer tilt of one 9000-sample trial (two planes) by
// AccelerometerTilt against the same-run baseline of std::atan2 per sample.
void BM_AccelerometerTilt(benchmark::State& state) {
  const Eigen::MatrixXd& f = Recording().trials[0].sensors[1].acceleration;
  for (auto _ : state) {
    Eigen::MatrixXd tilt = AccelerometerTilt(f);
    benchmark::DoNotOptimize(tilt.data());
  }
}
BENCHMARK(BM_AccelerometerTilt)->Unit(benchmark::kMicrosecond);

void BM_Atan2Baseline(benchmark::State& state) {
  const Eigen::MatrixXd& f = Recording().trials[0].sensors[1].acceleration;
  for (auto _ : state) {
    Eigen::MatrixXd tilt(f.rows(), 2);
    for (Eigen::Index k = 0; k < f.rows(); ++k) {
      tilt(k, 0) = std::atan2(-f(k, 0), f(k, 2));
      tilt(k, 1) = std::atan2(-f(k, 1), f(k, 2));
    }
    benchmark::DoNotOptimize(tilt.data());
  }
}
BENCHMARK(BM_Atan2Baseline)->Unit(benchmark::kMicrosecond);

// Argument: ImuOptions::threads (1: the library default; 2: the service's).
// With 2, CPU time counts only the calling thread: read the wall time.
void BM_DeriveSwayStates(benchmark::State& state) {
  const ImuRecording& rec = Recording();
  ImuOptions options = Options();
  options.threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    SwayStatesResult r = DeriveSwayStates(rec, options);
    benchmark::DoNotOptimize(r.trials.back().states.data());
  }
}
BENCHMARK(BM_DeriveSwayStates)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMicrosecond);

void BM_Cr10OnDerivedStates(benchmark::State& state) {
  const SwayStatesResult r = DeriveSwayStates(Recording(), Options());
  identification::TrialSet set;
  set.sample_period = 0.01;
  for (const SwayTrialStates& t : r.trials) set.trials.push_back(t.states);
  identification::EstimatorOptions eo;  // CR(10) with jackknife, the service default
  for (auto _ : state) {
    identification::Estimate e = identification::EstimateCr(set, eo);
    benchmark::DoNotOptimize(e.A.data());
  }
}
BENCHMARK(BM_Cr10OnDerivedStates)->Unit(benchmark::kMicrosecond);

void BM_SwayMeasures9000(benchmark::State& state) {
  const SwayStatesResult r = DeriveSwayStates(Recording(), Options());
  const Eigen::MatrixXd tilt = r.trials[0].segment_tilt[1].leftCols(2);
  for (auto _ : state) {
    SwayMeasures m = ComputeSwayMeasures(tilt, 0.01);
    benchmark::DoNotOptimize(m.confidence_ellipse_area);
  }
}
BENCHMARK(BM_SwayMeasures9000)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace balance::imu

BENCHMARK_MAIN();
