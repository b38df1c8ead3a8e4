// What a cohort run scores: a manifest CSV or a directory of recordings.
#pragma once

#include <string>
#include <vector>

namespace balance::clients {

/// One subject (or session) of a cohort.
struct CohortSubject {
  /// The user's pseudonym: letters, digits, '.', '_', '-' (it names the
  /// subject's result file); never sent to the server.
  std::string pseudonym;
  /// Trial files of the recording.
  std::vector<std::string> files;
  /// 0 when not given.
  double body_mass_kg = 0.0;
  double body_height_m = 0.0;
  std::string condition;
};

/// Reads a manifest: CSV with a header naming the columns (any order):
/// pseudonym, trials (';'-separated file names, relative to the manifest's
/// directory), and optionally body_mass_kg, body_height_m, condition.
/// Throws InputError naming the manifest, line and column.
std::vector<CohortSubject> ReadManifest(const std::string& path);

/// A directory: each subdirectory is a subject (its regular files, sorted,
/// are the trials; pseudonym = the subdirectory's name) and each regular
/// file directly in it a single-trial subject (pseudonym = the file's stem).
/// Hidden entries are skipped. Throws InputError when empty.
std::vector<CohortSubject> ListCohortDirectory(const std::string& dir);

/// Throws InputError (naming source and line) when pseudonym is not usable.
void CheckPseudonym(const std::string& pseudonym, const std::string& source, size_t line);

}  // namespace balance::clients
