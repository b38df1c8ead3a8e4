// balance-id lqr: LQR gain for the double inverted pendulum (Lee 2021
// cases 1 and 2) or any plant given in --request.
#include "balance/v1/balance.pb.h"
#include "clients/cli/command.h"
#include "clients/cli/flag_checks.h"
#include "clients/cli/output.h"

namespace balance::clients {
namespace {

class LqrCommand final : public Command {
 public:
  void AddOptions(CLI::App& app) override {
    app.add_option("--request", request_file_, "DesignLqrRequest as proto3 JSON (any plant, Q, R)")
        ->check(CLI::ExistingFile);
    case_ = app.add_option("--case", case_value_, "LQR case of Lee 2021 (1 or 2)")->check(CLI::Range(1, 2));
    mass_ = app.add_option("--body-mass-kg", mass_kg_, "pendulum body mass")->check(PositiveNumber());
    height_ = app.add_option("--body-height-m", height_m_, "pendulum body height")->check(PositiveNumber());
    domain_ = app.add_option("--domain", domain_value_, "continuous or discrete")
                  ->check(CLI::IsMember({"continuous", "discrete"}));
    period_ = app.add_option("--sample-period", period_s_, "sample period for discrete design, s")
                  ->check(PositiveNumber());
    discretization_ = app.add_option("--discretization", discretization_value_, "semi-implicit-euler or zoh")
                          ->check(CLI::IsMember({"semi-implicit-euler", "zoh"}));
  }

  int Run(Context& context) override {
    v1::DesignLqrRequest request;
    if (!request_file_.empty()) LoadRequestJson(request_file_, &request);
    if (case_->count()) request.set_lqr_case(case_value_ == 1 ? v1::LQR_CASE_1 : v1::LQR_CASE_2);
    if (mass_->count()) request.mutable_double_pendulum()->set_body_mass_kg(mass_kg_);
    if (height_->count()) request.mutable_double_pendulum()->set_body_height_m(height_m_);
    if (domain_->count()) {
      request.set_time_domain(domain_value_ == "discrete" ? v1::TIME_DOMAIN_DISCRETE : v1::TIME_DOMAIN_CONTINUOUS);
    }
    if (period_->count()) request.set_sample_period_s(period_s_);
    if (discretization_->count()) {
      request.set_discretization(discretization_value_ == "zoh" ? v1::DISCRETIZATION_ZERO_ORDER_HOLD
                                                               : v1::DISCRETIZATION_SEMI_IMPLICIT_EULER);
    }
    v1::DesignLqrResponse response;
    return CallAndPrint(context, "DesignLqr", request, &response);
  }

 private:
  std::string request_file_, domain_value_, discretization_value_;
  int case_value_ = 1;
  double mass_kg_ = 0, height_m_ = 0, period_s_ = 0;
  CLI::Option *case_ = nullptr, *mass_ = nullptr, *height_ = nullptr, *domain_ = nullptr,
              *period_ = nullptr, *discretization_ = nullptr;
};

}  // namespace

std::unique_ptr<Command> MakeLqrCommand() { return std::make_unique<LqrCommand>(); }

}  // namespace balance::clients
