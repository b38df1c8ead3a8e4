// Scores a cohort through ScoreCohort: over gRPC `streams` bidirectional
// streams (so the server computes on several cores), each with at most
// `window / streams` items in flight; a stream's writer reads and parses
// a subject's files only when a slot is free, so memory stays bounded.
// Over REST (connection.rest_url set) `streams` connections, each posting
// batches of `window / streams` items as NDJSON (rest_cohort.h) and
// reading the subjects of the next batch only after an answer.
// Each answer is written to <out>/subjects/<pseudonym>.json atomically,
// then recorded in the journal. Items answered UNAVAILABLE or
// RESOURCE_EXHAUSTED, and items of a broken stream, are retried with
// exponential back-off. The server only ever sees "item-<n>" ids.
#pragma once

#include <string>
#include <vector>

#include "clients/cohort/journal.h"
#include "clients/cohort/manifest.h"
#include "clients/cohort/progress.h"
#include "clients/io/recording_reader.h"
#include "clients/requests/identify_request.h"
#include "clients/transport/balance_client.h"

namespace balance::clients {

struct CohortSettings {
  ConnectionOptions connection;
  RecordingReadOptions read;
  IdentifySettings identify;
  /// Send the manifest's body mass/height (controller gains K).
  bool gains = false;
  /// Output directory (subjects/, journal.jsonl, summary.csv).
  std::string out_dir;
  /// Items in flight over all streams (>= streams).
  int window = 16;
  /// Parallel ScoreCohort streams (each with its own reader thread); over
  /// REST, parallel connections.
  int streams = 4;
  /// Deadline of one stream, s.
  double stream_timeout_s = 24 * 3600.0;
};

struct CohortOutcome {
  size_t total = 0;
  /// Done by an earlier run (in the journal).
  size_t skipped = 0;
  size_t ok = 0;
  /// Unreadable recordings (not sent).
  size_t input_errors = 0;
  /// Answered with an error by the server.
  size_t server_errors = 0;
  /// Server cache hits among this run's answers.
  size_t cache_hits = 0;
  /// Items never answered (the server stayed unreachable).
  size_t unfinished = 0;
  std::string last_stream_error;
};

/// <out_dir>/subjects/<pseudonym>.json
std::string SubjectResultPath(const std::string& out_dir, const std::string& pseudonym);

/// Whether an earlier run finished the subject: journaled (ok, or failed
/// with keep_errors) and its result file is there.
bool AlreadyDone(const Journal& journal, const std::string& out_dir, const std::string& pseudonym,
                 bool keep_errors);

/// Scores the subjects not AlreadyDone (failed ones are
/// retried unless keep_errors).
CohortOutcome RunCohort(const std::vector<CohortSubject>& subjects, const CohortSettings& settings,
                        Journal& journal, bool keep_errors, Progress& progress);

}  // namespace balance::clients
