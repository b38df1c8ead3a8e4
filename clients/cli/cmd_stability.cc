// balance-id stability: roots, stability boundary and optimal gains of the
// delayed PD model (Zelei, Milton, Stepan & Insperger 2021).
#include "balance/v1/balance.pb.h"
#include "clients/cli/command.h"
#include "clients/cli/flag_checks.h"
#include "clients/cli/output.h"
#include "clients/io/atomic_file.h"

namespace balance::clients {
namespace {

class StabilityCommand final : public Command {
 public:
  void AddOptions(CLI::App& app) override {
    app.add_option("--request", request_file_, "AnalyzeDelayStabilityRequest as proto3 JSON")
        ->check(CLI::ExistingFile);
    a_ = app.add_option("--a-per-s2", a_value_, "the pendulum's a = g/h-like constant, s^-2");
    tau_ = app.add_option("--tau", tau_value_, "feedback delay, s")->check(PositiveNumber());
    app.add_option("--point", points_, "gain point p,d to get roots for (repeatable)")->expected(1)->allow_extra_args(false)->take_all();
    measured_ = app.add_option("--measured", measured_text_, "measured gains p,d");
    roots_ = app.add_option("--roots-per-point", roots_value_, "roots per point")->check(CLI::Range(1, 1000));
    app.add_option("--svg", svg_file_, "also draw the chart and write it to this SVG file");
  }

  int Run(Context& context) override {
    v1::AnalyzeDelayStabilityRequest request;
    if (!request_file_.empty()) LoadRequestJson(request_file_, &request);
    if (a_->count()) request.set_a_per_s2(a_value_);
    if (tau_->count()) request.set_tau_s(tau_value_);
    for (const std::string& text : points_) {
      const auto pd = ParseNumberList(text, "--point", 2);
      auto* point = request.add_points();
      point->set_p_per_s2(pd[0]);
      point->set_d_per_s(pd[1]);
    }
    if (measured_->count()) {
      const auto pd = ParseNumberList(measured_text_, "--measured", 2);
      request.mutable_measured()->set_p_per_s2(pd[0]);
      request.mutable_measured()->set_d_per_s(pd[1]);
    }
    if (roots_->count()) request.set_roots_per_point(roots_value_);
    if (!svg_file_.empty()) request.set_include_svg(true);
    v1::AnalyzeDelayStabilityResponse response;
    const int status = CallAndPrint(context, "AnalyzeDelayStability", request, &response);
    if (status == kExitOk && !svg_file_.empty()) WriteFileAtomically(svg_file_, response.svg());
    return status;
  }

 private:
  std::string request_file_, measured_text_, svg_file_;
  std::vector<std::string> points_;
  double a_value_ = 0, tau_value_ = 0;
  uint32_t roots_value_ = 0;
  CLI::Option *a_ = nullptr, *tau_ = nullptr, *measured_ = nullptr, *roots_ = nullptr;
};

}  // namespace

std::unique_ptr<Command> MakeStabilityCommand() { return std::make_unique<StabilityCommand>(); }

}  // namespace balance::clients
