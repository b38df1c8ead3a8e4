#include "core/control/lee_paper_case.h"

#include <cmath>

#include "core/common/check.h"
#include "core/control/discretization.h"

namespace balance::control {

LeePaperCase MakeLeePaperCase(int case_number, double dt) {
  Require(std::isfinite(dt) && dt > 0.0 && dt <= 1.0, "MakeLeePaperCase",
          Argument("dt"), "must be in (0, 1] s");
  LeePaperCase c;
  c.case_number = case_number;
  c.dt = dt;
  c.weights = LeePaperLqrWeights(case_number);  // validates case_number
  c.parameters = DipParameters::Table1();
  c.continuous = LinearizeDipUpright(c.parameters);
  c.discrete = ContinuousToDiscrete(c.continuous, dt, DiscretizationMethod::kSemiImplicitEuler);
  c.lqr = SolveContinuousLqr(c.continuous.A, c.continuous.B, c.weights.Q, c.weights.R);
  c.A_cl_continuous = c.continuous.A - c.continuous.B * c.lqr.K;
  c.A_cl_discrete = c.discrete.A - c.discrete.B * c.lqr.K;
  return c;
}

}  // namespace balance::control
