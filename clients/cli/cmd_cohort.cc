// balance-id cohort: IdentifySystem for every subject of a manifest or a
// directory through ScoreCohort (gRPC streams, or NDJSON batches over
// REST), resumable (cohort/runner.h).
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "clients/cli/command.h"
#include "clients/cli/recording_flags.h"
#include "clients/cohort/journal.h"
#include "clients/cohort/manifest.h"
#include "clients/cohort/progress.h"
#include "clients/cohort/runner.h"
#include "clients/cohort/summary.h"
#include "clients/io/atomic_file.h"
#include "clients/io/input_error.h"

namespace balance::clients {
namespace {

class CohortCommand final : public Command {
 public:
  void AddOptions(CLI::App& app) override {
    auto* manifest = app.add_option("--manifest", manifest_,
                                    "CSV: pseudonym,trials[,body_mass_kg,body_height_m,condition]")
                         ->check(CLI::ExistingFile);
    app.add_option("--dir", dir_, "directory: a subdirectory per subject, or a file per subject")
        ->check(CLI::ExistingDirectory)
        ->excludes(manifest);
    app.add_option("--out", settings_.out_dir, "output directory: summary.csv, subjects/*.json, journal.jsonl")
        ->required();
    recording_.Add(app);
    settings_.identify.AddFlags(app);
    app.add_flag("--gains", settings_.gains, "send the manifest's body mass/height: gains K (Lee 2021 eq. 13)");
    app.add_option("--window", settings_.window, "items in flight over all streams")
        ->check(CLI::Range(1, 1024))
        ->capture_default_str();
    app.add_option("--streams", settings_.streams, "parallel ScoreCohort streams (REST: connections)")
        ->check(CLI::Range(1, 64))
        ->capture_default_str();
    app.add_flag("--keep-errors", keep_errors_, "on resume, do not retry subjects that failed");
    app.add_option("--progress", progress_, "auto (bar on a terminal), bar, lines or none")
        ->check(CLI::IsMember({"auto", "bar", "lines", "none"}));
  }

  int Run(Context& context) override {
    if (manifest_.empty() == dir_.empty()) throw InputError("cohort: give --manifest or --dir");
    const std::vector<CohortSubject> subjects =
        manifest_.empty() ? ListCohortDirectory(dir_) : ReadManifest(manifest_);
    settings_.connection = context.global.connection;
    settings_.read = recording_.Options();
    settings_.streams = std::min(settings_.streams, settings_.window);
    std::error_code ec;
    std::filesystem::create_directories(settings_.out_dir + "/subjects", ec);
    if (ec) throw InputError(settings_.out_dir + ": cannot create the output directory");

    Journal journal(settings_.out_dir + "/journal.jsonl");
    size_t already = 0;
    for (const auto& s : subjects) already += AlreadyDone(journal, settings_.out_dir, s.pseudonym, keep_errors_);
    const bool tty = ::isatty(STDERR_FILENO) == 1;
    const bool bar = progress_ == "bar" || (progress_ == "auto" && tty);
    std::ostringstream sink;
    Progress progress(progress_ == "none" ? static_cast<std::ostream&>(sink) : context.err, bar,
                      subjects.size(), already);
    const CohortOutcome outcome = RunCohort(subjects, settings_, journal, keep_errors_, progress);
    progress.Done();
    WriteFileAtomically(settings_.out_dir + "/summary.csv", FormatSummaryCsv(settings_.out_dir, subjects));

    nlohmann::ordered_json report = {{"subjects", outcome.total},   {"skipped", outcome.skipped},
                                     {"ok", outcome.ok},            {"input_errors", outcome.input_errors},
                                     {"server_errors", outcome.server_errors},
                                     {"cache_hits", outcome.cache_hits}, {"unfinished", outcome.unfinished},
                                     {"summary", settings_.out_dir + "/summary.csv"}};
    if (context.global.output == OutputFormat::kJson) {
      context.out << report.dump() << "\n";
    } else {
      for (const auto& [key, value] : report.items()) {
        context.out << key << std::string(15 - std::min<size_t>(14, key.size()), ' ')
                    << (value.is_string() ? value.get<std::string>() : value.dump()) << "\n";
      }
    }
    if (outcome.unfinished > 0) {
      context.err << "balance-id: cohort: " << outcome.unfinished << " subjects not scored ("
                  << outcome.last_stream_error << "); run the same command again to resume\n";
      return kExitUnreachable;
    }
    if (outcome.server_errors > 0) return kExitServer;
    if (outcome.input_errors > 0) return kExitInput;
    return kExitOk;
  }

 private:
  std::string manifest_, dir_, progress_ = "auto";
  RecordingFlags recording_;
  CohortSettings settings_;
  bool keep_errors_ = false;
};

}  // namespace

std::unique_ptr<Command> MakeCohortCommand() { return std::make_unique<CohortCommand>(); }

}  // namespace balance::clients
