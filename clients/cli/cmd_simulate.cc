// balance-id simulate: seeded trials of the scalar system (Lee 2021 eq. 14)
// or the nonlinear double inverted pendulum; --out-dir writes each trial
// as a CSV file that `identify` reads back exactly.
#include <filesystem>

#include "balance/v1/balance.pb.h"
#include "clients/cli/command.h"
#include "clients/cli/flag_checks.h"
#include "clients/cli/output.h"
#include "clients/io/atomic_file.h"
#include "clients/io/csv_writer.h"
#include "clients/io/input_error.h"

namespace balance::clients {
namespace {

class SimulateCommand final : public Command {
 public:
  void AddOptions(CLI::App& app) override {
    app.add_option("--request", request_file_, "SimulateTrialsRequest as proto3 JSON")->check(CLI::ExistingFile);
    scalar_a_ = app.add_option("--scalar-a", a_, "scalar system x[t+1] = a x[t] + w[t] with this a");
    noise_ = app.add_option("--process-noise-sd", process_sd_, "scalar: SD of w")->check(NonNegativeNumber());
    dip_ = app.add_option("--pendulum-case", dip_case_, "double inverted pendulum with LQR case 1 or 2")
               ->check(CLI::Range(1, 2))
               ->excludes(scalar_a_);
    trials_ = app.add_option("--trials", trial_count_, "number of trials")->check(CLI::Range(1u, 100000u));
    samples_ = app.add_option("--samples", samples_per_trial_, "samples per trial")->check(CLI::Range(2u, 100000000u));
    period_ = app.add_option("--sample-period", period_s_, "sample period, s")->check(PositiveNumber());
    seed_ = app.add_option("--seed", seed_value_, "random seed");
    app.add_option("--out-dir", out_dir_, "write trial<k>.csv files here");
  }

  int Run(Context& context) override {
    v1::SimulateTrialsRequest request;
    if (!request_file_.empty()) LoadRequestJson(request_file_, &request);
    if (scalar_a_->count()) request.mutable_scalar()->set_a(a_);
    if (noise_->count()) request.mutable_scalar()->set_process_noise_sd(process_sd_);
    if (dip_->count()) {
      request.mutable_pendulum()->set_lqr_case(dip_case_ == 1 ? v1::LQR_CASE_1 : v1::LQR_CASE_2);
    }
    if (trials_->count()) request.set_trial_count(trial_count_);
    if (samples_->count()) request.set_samples_per_trial(samples_per_trial_);
    if (period_->count()) request.set_sample_period_s(period_s_);
    if (seed_->count()) request.set_seed(seed_value_);
    v1::SimulateTrialsResponse response;
    const CallStatus status = context.client().Call("SimulateTrials", request, &response);
    if (!status.ok) {
      PrintCallError(status, "SimulateTrials", context.err);
      return ExitStatusFor(status);
    }
    if (!out_dir_.empty()) WriteTrials(response.recording());
    // The samples go to files (or --json), not to the table.
    if (context.global.output == OutputFormat::kTable) {
      const v1::Recording& r = response.recording();
      context.out << "recording: " << r.trials_size() << " trial(s) x " << r.channel_count()
                  << " channel(s), dt = " << r.sample_period_s() << " s\n";
      if (!out_dir_.empty()) context.out << "written: " << out_dir_ << "/trial1.csv ... trial" << r.trials_size() << ".csv\n";
      response.clear_recording();
    }
    PrintMessage(response, context.global.output, context.out);
    return kExitOk;
  }

 private:
  void WriteTrials(const v1::Recording& r) const {
    std::error_code ec;
    std::filesystem::create_directories(out_dir_, ec);
    if (ec) throw InputError(out_dir_ + ": cannot create the directory");
    const size_t channels = r.channel_count();
    std::vector<std::string> names(r.channel_names().begin(), r.channel_names().end());
    std::vector<std::string> units(r.channel_units().begin(), r.channel_units().end());
    for (size_t c = names.size(); c < channels; ++c) names.push_back("x" + std::to_string(c + 1));
    for (int k = 0; k < r.trials_size(); ++k) {
      const auto& data = r.trials(k).data();
      WriteFileAtomically(out_dir_ + "/trial" + std::to_string(k + 1) + ".csv",
                          FormatTrialCsv(names, units, r.sample_period_s(), data.data(),
                                         static_cast<size_t>(data.size()) / channels));
    }
  }

  std::string request_file_, out_dir_;
  double a_ = 0, process_sd_ = 0, period_s_ = 0;
  int dip_case_ = 1;
  uint32_t trial_count_ = 0, samples_per_trial_ = 0;
  uint64_t seed_value_ = 0;
  CLI::Option *scalar_a_ = nullptr, *noise_ = nullptr, *dip_ = nullptr, *trials_ = nullptr,
              *samples_ = nullptr, *period_ = nullptr, *seed_ = nullptr;
};

}  // namespace

std::unique_ptr<Command> MakeSimulateCommand() { return std::make_unique<SimulateCommand>(); }

}  // namespace balance::clients
