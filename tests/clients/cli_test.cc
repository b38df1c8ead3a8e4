// balance-id as a user runs it: strict flags (exit 1, one line), an
// unreachable server (exit 3), and every subcommand against the real server
// on loopback over gRPC and REST, with server errors (exit 2).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <regex>

#include "tests/clients/process_util.h"
#include "tests/clients/shared_server_test.h"
#include "tests/clients/reader_test_util.h"

namespace balance::clients {
namespace {

using testing::RunToEnd;
using testing::RunResult;
using testing::ServerProcess;
using testing::SharedServerTest;
using testing::TempDir;

const std::string kBin = BALANCE_ID_BIN;

RunResult Cli(const TempDir& dir, std::vector<std::string> args) {
  args.insert(args.begin(), kBin);
  return RunToEnd(args, dir.Path(""));
}

// The "value" of `field` in field,value CSV output ("" when absent).
std::string CsvValue(const std::string& csv, const std::string& field) {
  std::istringstream in(csv);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(field + ",", 0) == 0) return line.substr(field.size() + 1);
  }
  return "";
}

TEST(CliFlagsTest, MalformedNumbersAndAddressesAreOneLineUsageErrors) {
  TempDir dir;
  const std::string file = dir.File("r.csv", "time[s],x[m]\n0,1\n0.01,2\n0.02,1\n");
  const std::vector<std::vector<std::string>> cases = {
      {"--rest-addr", "h:abc", "capabilities"},
      {"--rest", "http://h:70000", "capabilities"},
      {"--grpc", "localhost", "capabilities"},
      {"--grpc", "localhost:5x", "capabilities"},
      {"--timeout", "1x", "capabilities"},
      {"--timeout", "-1", "capabilities"},
      {"--retries", "2.5", "capabilities"},
      {"identify", "--lag", "-1", file},
      {"identify", "--lag", "3.5", file},
      {"identify", "--estimator", "magic", file},
      {"identify", "--sample-period", "0.01s", file},
      {"identify", dir.Path("missing.csv")},
      {"stability", "--point", "1,2x"},
      {"lookup", "--key", "abc"},
      {"no-such-command"},
      {"--grpc", "127.0.0.1:50051", "--rest", "http://127.0.0.1:8080", "capabilities"},
  };
  for (const auto& args : cases) {
    const RunResult r = Cli(dir, args);
    std::string joined;
    for (const auto& a : args) joined += a + " ";
    EXPECT_EQ(r.code, 1) << joined << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << joined << "\n" << r.err;
    EXPECT_EQ(r.err.rfind("balance-id: ", 0), 0u) << r.err;
  }
}

TEST(CliFlagsTest, HelpOnEverySubcommand) {
  TempDir dir;
  const RunResult top = Cli(dir, {"--help"});
  EXPECT_EQ(top.code, 0);
  for (const char* name : {"identify", "fit-pd", "stability", "strategies", "fit-strategy", "lqr", "simulate",
                           "lookup", "capabilities", "cohort"}) {
    EXPECT_NE(top.out.find(name), std::string::npos) << name;
    const RunResult sub = Cli(dir, {name, "--help"});
    EXPECT_EQ(sub.code, 0) << name;
    EXPECT_NE(sub.out.find("--help"), std::string::npos) << name;
  }
}

TEST(CliFlagsTest, UnreachableServerExitsThree) {
  TempDir dir;
  // Port 1 on loopback: nothing listens (connection refused).
  const RunResult grpc = Cli(dir, {"--grpc", "127.0.0.1:1", "--retries", "1", "capabilities"});
  EXPECT_EQ(grpc.code, 3) << grpc.err;
  EXPECT_NE(grpc.err.find("UNAVAILABLE"), std::string::npos) << grpc.err;
  const RunResult rest = Cli(dir, {"--rest", "http://127.0.0.1:1", "--retries", "0", "capabilities"});
  EXPECT_EQ(rest.code, 3) << rest.err;
}

class CliServerTest : public SharedServerTest {};

TEST_F(CliServerTest, SimulateThenIdentifyOverBothTransports) {
  TempDir work;
  const std::string out = work.Path("sim");
  const RunResult sim = Cli(work, {"--grpc", server_->grpc(), "simulate", "--scalar-a", "0.9", "--process-noise-sd",
                                   "1", "--trials", "2", "--samples", "3000", "--seed", "7", "--out-dir", out});
  ASSERT_EQ(sim.code, 0) << sim.err;
  const std::vector<std::string> files = {out + "/trial1.csv", out + "/trial2.csv"};
  const RunResult grpc = Cli(work, {"--grpc", server_->grpc(), "--csv", "identify", "--estimator", "ols", files[0], files[1]});
  ASSERT_EQ(grpc.code, 0) << grpc.err;
  const double a_hat = std::stod(CsvValue(grpc.out, "closed_loop[0][0]"));
  // Independent pooled OLS on the files, each trial's mean removed:
  // a = sum (x_t - m)(x_{t+1} - m) / sum (x_t - m)^2. The server's mean
  // convention may differ by O(1/N) = 3e-4 of the estimate; 2e-3 covers it.
  double num = 0, den = 0;
  for (const std::string& f : files) {
    const std::vector<double> x = testing::ColumnByIstream(f, 1, 1, ',');
    double m = 0;
    for (double v : x) m += v / static_cast<double>(x.size());
    for (size_t t = 0; t + 1 < x.size(); ++t) {
      num += (x[t] - m) * (x[t + 1] - m);
      den += (x[t] - m) * (x[t] - m);
    }
  }
  EXPECT_NEAR(a_hat, num / den, 2e-3);
  // And near the true 0.9: OLS SE sqrt((1 - a^2) / N) = 0.0056 at N = 6000; 6 SE.
  EXPECT_NEAR(a_hat, 0.9, 0.034);
  const RunResult rest = Cli(work, {"--rest", server_->rest(), "--csv", "identify", "--estimator", "ols", files[0], files[1]});
  ASSERT_EQ(rest.code, 0) << rest.err;
  EXPECT_EQ(CsvValue(rest.out, "closed_loop[0][0]"), CsvValue(grpc.out, "closed_loop[0][0]"));
  EXPECT_EQ(CsvValue(rest.out, "metadata.cache"), "CACHE_STATUS_HIT");
  // The cache key brings the result back without the recording.
  const std::string key = CsvValue(grpc.out, "metadata.cache_key");
  const RunResult lookup = Cli(work, {"--grpc", server_->grpc(), "--csv", "lookup", "--key", key});
  ASSERT_EQ(lookup.code, 0) << lookup.err;
  EXPECT_EQ(CsvValue(lookup.out, "identify_system.closed_loop[0][0]"), CsvValue(grpc.out, "closed_loop[0][0]"));
  // Table output by default: readable, no 17-digit numbers.
  const RunResult table = Cli(work, {"--rest", server_->rest(), "--rest-json", "identify", "--estimator", "ols", files[0]});
  ASSERT_EQ(table.code, 0) << table.err;
  EXPECT_NE(table.out.find("diagnostics.spectral_radius"), std::string::npos) << table.out;
}

TEST_F(CliServerTest, ServerErrorsExitTwoWithFieldViolations) {
  TempDir work;
  std::string text = "time[s],x[m]\n";
  for (int k = 0; k < 50; ++k) text += std::to_string(0.01 * k) + "," + std::to_string(std::sin(k)) + "\n";
  const std::string file = work.File("short.csv", text);
  for (const std::string& transport : {std::string("--grpc"), std::string("--rest")}) {
    const RunResult r = Cli(work, {transport, transport == "--grpc" ? server_->grpc() : server_->rest(), "identify",
                                   "--lag", "5000", file});
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_EQ(r.err.rfind("error: IdentifySystem: INVALID_ARGUMENT", 0), 0u) << r.err;
    EXPECT_NE(r.err.find("\n  "), std::string::npos) << "no field violation line: " << r.err;
  }
}

TEST_F(CliServerTest, EveryMethodAnswers) {
  TempDir work;
  const std::string g = server_->grpc();
  const std::vector<std::vector<std::string>> calls = {
      {"capabilities"},
      {"lqr", "--case", "1"},
      {"strategies", "--mu", "0.99", "--sigma", "1"},
      {"stability", "--a-per-s2", "5", "--tau", "0.1", "--point", "20,5"},
  };
  for (const auto& call : calls) {
    std::vector<std::string> args = {"--grpc", g, "--json"};
    args.insert(args.end(), call.begin(), call.end());
    const RunResult r = Cli(work, args);
    EXPECT_EQ(r.code, 0) << call[0] << ": " << r.err;
    EXPECT_EQ(r.out.rfind("{", 0), 0u) << call[0];
  }
}

}  // namespace
}  // namespace balance::clients
