// balance-id report --out FILE.html (FILE... | --response assess.json): one
// self-contained HTML page for a subject: sway traces and stabilogram, the
// sway measures, closed-loop eigenvalues, gains with jackknife errors,
// calibration and warnings. From recording files it calls AssessBalance
// with return_states; from a saved `assess --json --return-states` response
// it needs no server. --push FILE... adds push-recovery trials (one tilt
// column each, as for fit-pd): FitDelayedPd and AnalyzeDelayStability give
// the fits and the delayed-PD stability chart (Zelei et al. 2021, Fig. 3).
#include "balance/v1/balance.pb.h"
#include "clients/cli/command.h"
#include "clients/cli/flag_checks.h"
#include "clients/cli/output.h"
#include "clients/io/atomic_file.h"
#include "clients/io/input_error.h"
#include "clients/report/assess_request.h"
#include "clients/report/html_report.h"
#include "clients/requests/push_request.h"

namespace balance::clients {
namespace {

class ReportCommand final : public Command {
 public:
  void AddOptions(CLI::App& app) override {
    app.add_option("files", files_, "trial files, as for assess")->check(CLI::ExistingFile);
    app.add_option("--response", response_file_, "an AssessBalance response saved by assess --json --return-states")
        ->check(CLI::ExistingFile);
    app.add_option("--out", out_, "the HTML file to write")->required();
    app.add_option("--subject", info_.subject, "pseudonym shown as the page title (default 'subject')");
    flags_.Add(app);
    app.add_option("--push", push_files_, "push-recovery trials, one tilt column (rad or deg) each, as for fit-pd")
        ->check(CLI::ExistingFile)
        ->group("Push recovery");
    app.add_option("--push-column", push_column_, "the tilt column of the --push files (name or 1-based index)")
        ->group("Push recovery");
    push_fit_.Add(*app.add_option_group("Push recovery"), "push-");
  }

  int Run(Context& context) override {
    if (files_.empty() == response_file_.empty()) throw InputError("report: give trial files or --response, not both");
    v1::AssessBalanceResponse response;
    if (!response_file_.empty()) {
      LoadRequestJson(response_file_, &response);
      info_.source = response_file_;
    } else {
      flags_.return_states = true;  // the traces need the states
      const v1::AssessBalanceRequest request = flags_.MakeRequest(files_);
      const CallStatus status = context.client().Call("AssessBalance", request, &response);
      if (!status.ok) {
        PrintCallError(status, "AssessBalance", context.err);
        return ExitStatusFor(status);
      }
      for (const std::string& f : files_) info_.source += (info_.source.empty() ? "" : ", ") + BaseName(f);
    }
    PushAnalysis push;
    if (!push_files_.empty()) {
      v1::FitDelayedPdRequest fit;
      RecordingReadOptions read;
      if (!push_column_.empty()) read.columns = {push_column_};
      SetTiltTrials(push_files_, read, &fit);
      push_fit_.Apply(&fit);
      for (const std::string& f : push_files_) push.sources.push_back(BaseName(f));
      std::string method;
      const CallStatus status = AnalyzePush(context.client(), fit, &push, &method);
      if (!status.ok) {
        PrintCallError(status, method, context.err);
        return ExitStatusFor(status);
      }
    }
    WriteFileAtomically(out_, RenderHtmlReport(response, info_, push_files_.empty() ? nullptr : &push));
    context.out << "report  " << out_ << "\n";
    return kExitOk;
  }

 private:
  static std::string BaseName(const std::string& path) {
    const size_t slash = path.find_last_of('/');
    return slash == std::string::npos ? path : path.substr(slash + 1);
  }

  std::vector<std::string> files_;
  std::string response_file_, out_;
  std::vector<std::string> push_files_;
  std::string push_column_;
  PushFitFlags push_fit_;
  ReportInfo info_;
  AssessFlags flags_;
};

}  // namespace

std::unique_ptr<Command> MakeReportCommand() { return std::make_unique<ReportCommand>(); }

}  // namespace balance::clients
