// balance-id strategies: Kuo 1995's ankle/hip strategy model for the
// objective parameters (mu, sigma).
#include "balance/v1/balance.pb.h"
#include "clients/cli/command.h"
#include "clients/cli/flag_checks.h"
#include "clients/cli/output.h"

namespace balance::clients {
namespace {

class StrategiesCommand final : public Command {
 public:
  void AddOptions(CLI::App& app) override {
    app.add_option("--request", request_file_, "AnalyzeStrategiesRequest as proto3 JSON")
        ->check(CLI::ExistingFile);
    mu_ = app.add_option("--mu", mu_value_, "weight of the COM-acceleration objective");
    sigma_ = app.add_option("--sigma", sigma_value_, "weight of the hip objective");
    phi_ = app.add_option("--phi-rad", phi_value_, "hip angle constraint, rad");
    angles_ = app.add_option("--initial-angles-rad", angles_text_, "ankle,hip initial angles, rad");
    duration_ = app.add_option("--duration", duration_s_, "response duration, s")->check(PositiveNumber());
    period_ = app.add_option("--sample-period", period_s_, "response sample period, s")->check(PositiveNumber());
    app.add_flag("--delay-margin", delay_margin_, "include the delay margin");
    app.add_flag("--joint-torques", joint_torques_, "include the joint torques");
  }

  int Run(Context& context) override {
    v1::AnalyzeStrategiesRequest request;
    if (!request_file_.empty()) LoadRequestJson(request_file_, &request);
    if (mu_->count()) request.set_mu(mu_value_);
    if (sigma_->count()) request.set_sigma(sigma_value_);
    if (phi_->count()) request.set_phi_rad(phi_value_);
    if (angles_->count()) {
      request.clear_initial_angles_rad();
      for (double a : ParseNumberList(angles_text_, "--initial-angles-rad", 2)) request.add_initial_angles_rad(a);
    }
    if (duration_->count()) request.set_duration_s(duration_s_);
    if (period_->count()) request.set_sample_period_s(period_s_);
    if (delay_margin_) request.set_include_delay_margin(true);
    if (joint_torques_) request.set_include_joint_torques(true);
    v1::AnalyzeStrategiesResponse response;
    return CallAndPrint(context, "AnalyzeStrategies", request, &response);
  }

 private:
  std::string request_file_, angles_text_;
  double mu_value_ = 0, sigma_value_ = 0, phi_value_ = 0, duration_s_ = 0, period_s_ = 0;
  bool delay_margin_ = false, joint_torques_ = false;
  CLI::Option *mu_ = nullptr, *sigma_ = nullptr, *phi_ = nullptr, *angles_ = nullptr,
              *duration_ = nullptr, *period_ = nullptr;
};

}  // namespace

std::unique_ptr<Command> MakeStrategiesCommand() { return std::make_unique<StrategiesCommand>(); }

}  // namespace balance::clients
