// balance-id imu FILE...: what the server's IMU ingest would derive, computed
// locally by core/imu (the one subcommand that links it): mounting tilt,
// gyro bias, still-window statistics and the sway SD per trial.
#include "clients/cli/command.h"
#include "clients/io/input_error.h"
#include "clients/report/assess_request.h"
#include "clients/report/imu_preview.h"

namespace balance::clients {
namespace {

class ImuCommand final : public Command {
 public:
  void AddOptions(CLI::App& app) override {
    app.add_option("files", files_, "trial files: Xsens MT export, phone CSV, CSV/TSV with --acc/--gyr")
        ->check(CLI::ExistingFile);
    flags_.Add(app);
  }

  int Run(Context& context) override {
    const v1::AssessBalanceRequest request = flags_.MakeRequest(files_);
    if (!request.has_imu()) throw InputError("imu: the files are not an IMU recording (see --acc/--gyr)");
    PrintImuPreview(PreviewImu(request.imu()), context.out);
    return kExitOk;
  }

 private:
  std::vector<std::string> files_;
  AssessFlags flags_;
};

}  // namespace

std::unique_ptr<Command> MakeImuCommand() { return std::make_unique<ImuCommand>(); }

}  // namespace balance::clients
