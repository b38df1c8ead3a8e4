// Builds FitDelayedPdRequest from push-recovery files (one file per trial,
// one tilt column in rad or deg) and the fit flags. Shared by `fit-pd` and
// `report --push`, so both send the same request for the same files.
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "balance/v1/balance.pb.h"
#include "clients/io/recording_reader.h"

namespace balance::clients {

/// Replaces the request's trials by the tilt of `files` (read with
/// `options`, units required); throws InputError unless every file gives
/// exactly one angle column.
void SetTiltTrials(const std::vector<std::string>& files, RecordingReadOptions options,
                   v1::FitDelayedPdRequest* request);

class PushFitFlags {
 public:
  /// Adds --direction, --t1, --release-time, --body-mass-kg, --body-height-m,
  /// --a-per-s2, --fit-window and --joint-refinement, each name after "--"
  /// prefixed by `prefix` (the report's "push-").
  void Add(CLI::App& app, const std::string& prefix = "");
  /// Applies the given flags to the request (every trial for the per-trial ones).
  void Apply(v1::FitDelayedPdRequest* request) const;

 private:
  std::string direction_;
  double t1_s_ = 0, release_s_ = 0, mass_kg_ = 0, height_m_ = 0, a_value_ = 0, window_s_ = 0;
  bool joint_ = false;
  CLI::Option *t1_ = nullptr, *release_ = nullptr, *mass_ = nullptr, *height_ = nullptr, *a_ = nullptr,
              *window_ = nullptr;
};

}  // namespace balance::clients
