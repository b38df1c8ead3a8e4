// Builds IdentifySystemRequest from a text recording and the identify
// settings (shared by `identify` and `cohort`, so a cohort item and a single
// call of the same files send the same request, hence the same result).
#pragma once

#include <CLI/CLI.hpp>

#include <string>

#include "balance/v1/balance.pb.h"
#include "clients/io/recording_reader.h"

namespace balance::clients {

struct IdentifySettings {
  /// "cr", "ols", "mvar" or "cr-single-lag"; "" = the request file's, or cr.
  std::string estimator;
  /// Lag m / order p; 0 = the server's default.
  uint32_t max_lag = 0;
  bool auto_lag = false;
  bool keep_mean = false;
  bool jackknife = false;
  bool poincare_sections = false;
  bool bypass_cache = false;
  /// A JSON IdentifySystemRequest whose fields (plant, measurement_matrix,
  /// ...) are the base of every request; "" = none.
  std::string request_file;

  /// Adds --estimator, --lag, --auto-lag, --keep-mean, --jackknife,
  /// --poincare, --bypass-cache, --request to app.
  void AddFlags(CLI::App& app);
};

/// The request: the base from request_file (if any), then the flags set,
/// then the recording (replacing any in the file). Body mass/height > 0
/// set plant.double_pendulum (gains K of Lee 2021 eq. 13).
v1::IdentifySystemRequest MakeIdentifyRequest(const TextRecording& recording,
                                              const IdentifySettings& settings,
                                              double body_mass_kg = 0.0,
                                              double body_height_m = 0.0);

/// Copies a text recording into a balance.v1.Recording.
void CopyRecording(const TextRecording& recording, v1::Recording* out);

}  // namespace balance::clients
