// IdentifySystem's iterative estimators: maximum likelihood by EM and
// two-step GMM (core/identification ml_estimator.h, gmm_estimator.h).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "balance/v1/identification.pb.h"
#include "core/identification/trials.h"

namespace balance::server {

/// What the gain computation needs from an estimate.
struct IterativeFit {
  Eigen::MatrixXd A;
  Eigen::MatrixXd standard_errors;              ///< empty without jackknife
  std::vector<Eigen::MatrixXd> replicates;      ///< leave-one-trial-out
};

/// ESTIMATOR_ML (semi-implicit-Euler structure when the request has a
/// plant, the general model otherwise) or ESTIMATOR_GMM (max_lag lag
/// equations). Fills out->iterative, out->diagnostics and warnings.
IterativeFit FitIterative(const balance::v1::IdentifySystemRequest& r,
                          const balance::identification::TrialSet& data,
                          balance::v1::IdentifySystemResponse* out);

}  // namespace balance::server
