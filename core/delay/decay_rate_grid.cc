#include "core/delay/decay_rate_grid.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <thread>

#include "core/common/check.h"
#include "core/delay/characteristic_function.h"

namespace balance::delay {

bool DecayRateGridOptions::IsValid(std::string* error) const {
  if (!roots.IsValid(error)) {
    if (error != nullptr) *error = "roots." + *error;
    return false;
  }
  if (threads < 1 || threads > 64) {
    if (error != nullptr) *error = "threads must be in [1, 64]";
    return false;
  }
  return true;
}

namespace {

void RequireAxis(const Eigen::Ref<const Eigen::VectorXd>& v,
                 const char* function, const char* name) {
  Require(v.size() >= 2 && v.size() <= 4000, function, Argument(name),
          "must have 2 to 4000 values");
  Require(AllFinite(v), function, Argument(name), "must be finite");
  for (Eigen::Index i = 1; i < v.size(); ++i)
    Require(v(i) > v(i - 1), function, Argument(name),
            "must be strictly increasing");
}

using C = std::complex<double>;

// Solves rows [row_begin, row_end) (dimensionless kernel).
void SolveRows(const DelayedPdPlant& plant,
               const Eigen::Ref<const Eigen::VectorXd>& p_values,
               const Eigen::Ref<const Eigen::VectorXd>& d_values,
               const DecayRateGridOptions& grid_options, int row_begin, int row_end,
               DecayRateGrid* grid, int* uncertified, int* cold, std::atomic<bool>* stopped) {
  const RootOptions& options = grid_options.roots;
  const double tau = plant.tau;
  std::vector<C> row_start;  // roots at the first point of the previous row
  for (int i = row_begin; i < row_end; ++i) {
    if (stopped->load(std::memory_order_relaxed) ||
        (grid_options.should_stop && grid_options.should_stop())) {
      stopped->store(true, std::memory_order_relaxed);
      return;
    }
    std::vector<C> previous = row_start;
    for (int j = 0; j < p_values.size(); ++j) {
      const DimensionlessCoefficients k =
          MakeDimensionless(plant.a, tau, p_values(j), d_values(i));
      const RightmostRoots r = internal::RightmostRootsDimensionless(
          k.a, k.p, k.d, options, previous.empty() ? nullptr : &previous);
      grid->gamma1(i, j) = r.gamma1 / tau;
      grid->omega1(i, j) = r.omega1 / tau;
      if (!r.certified) ++*uncertified;
      if (r.collocation_intervals_used > 0) ++*cold;
      previous = r.roots;
      if (j == 0) row_start = r.roots;
    }
  }
}

}  // namespace

DecayRateGrid ComputeDecayRateGrid(
    const DelayedPdPlant& plant,
    const Eigen::Ref<const Eigen::VectorXd>& p_values,
    const Eigen::Ref<const Eigen::VectorXd>& d_values,
    const DecayRateGridOptions& options) {
  constexpr const char* kFunction = "ComputeDecayRateGrid";
  internal::RequireValidPlant(plant, kFunction);
  RequireAxis(p_values, kFunction, "p_values");
  RequireAxis(d_values, kFunction, "d_values");
  Require(p_values.size() * d_values.size() <= 4000000, kFunction,
          Argument("d_values"),
          "must satisfy p_values.size() * d_values.size() <= 4e6");
  Require(p_values.cwiseAbs().maxCoeff() * plant.tau * plant.tau <= 1e8,
          kFunction, Argument("p_values"),
          "times tau^2 must be within [-1e8, 1e8]");
  Require(d_values.cwiseAbs().maxCoeff() * plant.tau <= 1e8, kFunction,
          Argument("d_values"), "times tau must be within [-1e8, 1e8]");
  RequireValid(options, kFunction);
  DecayRateGrid grid;
  grid.p_values = p_values;
  grid.d_values = d_values;
  const int rows = static_cast<int>(d_values.size());
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  grid.gamma1.setConstant(rows, p_values.size(), kNaN);
  grid.omega1.setConstant(rows, p_values.size(), kNaN);
  std::atomic<bool> stopped{false};
  const int threads = std::min(options.threads, rows);
  std::vector<int> uncertified(threads, 0), cold(threads, 0);
  std::vector<std::thread> workers;
  for (int t = 0; t < threads; ++t) {
    const int begin = rows * t / threads, end = rows * (t + 1) / threads;
    auto work = [&, t, begin, end] {
      SolveRows(plant, p_values, d_values, options, begin, end, &grid, &uncertified[t],
                &cold[t], &stopped);
    };
    if (threads == 1) work(); else workers.emplace_back(work);
  }
  for (auto& w : workers) w.join();
  for (int t = 0; t < threads; ++t) {
    grid.uncertified += uncertified[t];
    grid.cold_starts += cold[t];
  }
  grid.stopped = stopped.load();
  return grid;
}

namespace {

struct Segment {
  ChartPoint a, b;
};

bool Same(const ChartPoint& x, const ChartPoint& y) {
  return std::fabs(x.p - y.p) <= 1e-12 * (1 + std::fabs(x.p)) &&
         std::fabs(x.d - y.d) <= 1e-12 * (1 + std::fabs(x.d));
}

}  // namespace

std::vector<Polyline> ExtractContourLines(
    const Eigen::Ref<const Eigen::VectorXd>& p_values,
    const Eigen::Ref<const Eigen::VectorXd>& d_values,
    const Eigen::Ref<const Eigen::MatrixXd>& values, double level) {
  constexpr const char* kFunction = "ExtractContourLines";
  RequireAxis(p_values, kFunction, "p_values");
  RequireAxis(d_values, kFunction, "d_values");
  Require(values.rows() == d_values.size() && values.cols() == p_values.size(),
          kFunction, Argument("values"),
          "must be d_values.size() x p_values.size()");
  Require(AllFinite(values), kFunction, Argument("values"), "must be finite");
  Require(std::isfinite(level), kFunction, Argument("level"), "must be finite");
  // Marching squares: each cell edge with a sign change carries one crossing;
  // a cell has 0, 2 or 4 crossings (4: saddle, split by the cell mean).
  std::vector<Segment> segments;
  auto crossing = [&](int i0, int j0, int i1, int j1) {
    const double v0 = values(i0, j0) - level, v1 = values(i1, j1) - level;
    const double t = v0 / (v0 - v1);
    return ChartPoint{p_values(j0) + t * (p_values(j1) - p_values(j0)),
                      d_values(i0) + t * (d_values(i1) - d_values(i0))};
  };
  for (Eigen::Index i = 0; i + 1 < values.rows(); ++i) {
    for (Eigen::Index j = 0; j + 1 < values.cols(); ++j) {
      // Corners counter-clockwise: (i,j) (i,j+1) (i+1,j+1) (i+1,j).
      const int ci[4] = {int(i), int(i), int(i + 1), int(i + 1)};
      const int cj[4] = {int(j), int(j + 1), int(j + 1), int(j)};
      bool above[4];
      for (int k = 0; k < 4; ++k) above[k] = values(ci[k], cj[k]) >= level;
      std::vector<ChartPoint> points;
      for (int k = 0; k < 4; ++k) {
        const int l = (k + 1) % 4;
        if (above[k] != above[l])
          points.push_back(crossing(ci[k], cj[k], ci[l], cj[l]));
      }
      if (points.size() == 2) {
        // A corner exactly at the level yields a zero-length segment there;
        // dropping it keeps every vertex shared by at most two segments.
        if (!Same(points[0], points[1]))
          segments.push_back({points[0], points[1]});
      } else if (points.size() == 4) {
        const double mean = 0.25 * (values(i, j) + values(i, j + 1) +
                                    values(i + 1, j + 1) + values(i + 1, j));
        // Edge k joins corners k, k+1; pair edges so that the mean's side
        // is connected.
        if ((mean >= level) == above[0]) {
          segments.push_back({points[0], points[1]});
          segments.push_back({points[2], points[3]});
        } else {
          segments.push_back({points[3], points[0]});
          segments.push_back({points[1], points[2]});
        }
      }
    }
  }
  // Join segments sharing end points (quadratic in the number of segments
  // of one level, fine for chart-sized grids).
  std::vector<bool> used(segments.size(), false);
  std::vector<Polyline> lines;
  for (size_t s = 0; s < segments.size(); ++s) {
    if (used[s]) continue;
    used[s] = true;
    Polyline line = {segments[s].a, segments[s].b};
    for (bool grew = true; grew;) {
      grew = false;
      for (size_t t = 0; t < segments.size(); ++t) {
        if (used[t]) continue;
        const Segment& g = segments[t];
        if (Same(g.a, line.back())) { line.push_back(g.b); }
        else if (Same(g.b, line.back())) { line.push_back(g.a); }
        else if (Same(g.b, line.front())) { line.insert(line.begin(), g.a); }
        else if (Same(g.a, line.front())) { line.insert(line.begin(), g.b); }
        else continue;
        used[t] = true;
        grew = true;
      }
    }
    lines.push_back(std::move(line));
  }
  return lines;
}

}  // namespace balance::delay
