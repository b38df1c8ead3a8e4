// `balance-id cohort` on a simulated cohort of 200 subjects (5 trials x 9000
// samples x 4 channels each, CSV files written here) against the real
// server: killed with SIGKILL halfway, resumed without redoing finished
// subjects, and its summary equal to per-subject `identify` calls.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <map>
#include <random>
#include <set>

#include "tests/clients/process_util.h"
#include "tests/clients/reader_test_util.h"

namespace balance::clients {
namespace {

using testing::RunToEnd;
using testing::RunResult;
using testing::ServerProcess;
using testing::Slurp;
using testing::TempDir;

constexpr int kSubjects = 200, kTrials = 5, kSamples = 9000, kChannels = 4;

// x[t+1] = A x[t] + w[t], w ~ N(0, I): a stable A (spectral radius 0.95),
// the same for every subject, seeded per subject and trial.
const double kA[kChannels][kChannels] = {
    {0.95, 0.10, 0.00, 0.00}, {-0.05, 0.90, 0.00, 0.00}, {0.00, 0.00, 0.80, 0.20}, {0.00, 0.00, -0.10, 0.85}};

void WriteTrial(const std::string& path, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  double x[kChannels] = {0, 0, 0, 0};
  FILE* f = std::fopen(path.c_str(), "w");
  std::fprintf(f, "time[s],q1[rad],q2[rad],dq1[rad/s],dq2[rad/s]\n");
  for (int t = -200; t < kSamples; ++t) {  // 200 samples of burn-in
    if (t >= 0) std::fprintf(f, "%.2f,%.9g,%.9g,%.9g,%.9g\n", 0.01 * t, x[0], x[1], x[2], x[3]);
    double next[kChannels];
    for (int i = 0; i < kChannels; ++i) {
      next[i] = normal(rng);
      for (int j = 0; j < kChannels; ++j) next[i] += kA[i][j] * x[j];
    }
    std::copy(next, next + kChannels, x);
  }
  std::fclose(f);
}

std::vector<std::map<std::string, std::string>> ReadCsv(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  {
    std::stringstream h(line);
    std::string cell;
    while (std::getline(h, cell, ',')) header.push_back(cell);
  }
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    std::stringstream l(line);
    std::string cell;
    std::map<std::string, std::string> row;
    for (size_t c = 0; c < header.size() && std::getline(l, cell, ','); ++c) row[header[c]] = cell;
    rows.push_back(row);
  }
  return rows;
}

std::vector<nlohmann::json> JournalLines(const std::string& path) {
  std::vector<nlohmann::json> lines;
  std::istringstream in(Slurp(path));
  std::string line;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_object()) lines.push_back(j);
  }
  return lines;
}

// Writes `subjects` simulated subjects under dir and returns the manifest.
std::string WriteCohort(TempDir& dir, int subjects) {
  std::string manifest = "pseudonym,trials,condition\n";
  for (int s = 1; s <= subjects; ++s) {
    char id[16];
    std::snprintf(id, sizeof(id), "S%03d", s);
    std::string trials;
    for (int k = 1; k <= kTrials; ++k) {
      const std::string name = std::string(id) + "/trial" + std::to_string(k) + ".csv";
      std::filesystem::create_directories(dir.Path(id));
      WriteTrial(dir.Path(name), 1000u * s + k);
      trials += (k > 1 ? ";" : "") + name;
    }
    manifest += std::string(id) + "," + trials + "," + (s % 2 ? "eyes-open" : "eyes-closed") + "\n";
  }
  return dir.File("manifest.csv", manifest);
}

// Runs `cohort` and SIGKILLs it once `at_least` of the subjects are in the
// journal; returns how many were.
size_t KillPartWay(const std::vector<std::string>& cohort, TempDir& dir, const std::string& journal,
                   size_t subjects, size_t at_least) {
  const pid_t pid = testing::Spawn(cohort, dir.Path("run1.out"), dir.Path("run1.err"));
  if (pid <= 0) return 0;
  for (int i = 0; i < 6000 && JournalLines(journal).size() < at_least; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  kill(pid, SIGKILL);
  EXPECT_EQ(testing::Wait(pid), 128 + SIGKILL);
  const size_t done = JournalLines(journal).size();
  EXPECT_GE(done, at_least);
  EXPECT_LT(done, subjects) << "run 1 finished before it was killed";
  return done;
}

TEST(CohortTest, ResumesAfterSigkillAndMatchesPerSubjectIdentify) {
  TempDir dir;
  ServerProcess server(dir.Path(""));
  ASSERT_TRUE(server.up()) << "balance-id-server did not start";
  const std::string manifest_path = WriteCohort(dir, kSubjects);
  const std::string out = dir.Path("out");
  const std::string journal = out + "/journal.jsonl";
  const std::vector<std::string> cohort = {BALANCE_ID_BIN, "--grpc", server.grpc(), "cohort", "--manifest",
                                           manifest_path, "--out", out, "--estimator", "ols", "--window", "2",
                                           "--streams", "1", "--progress", "lines"};

  // Run 1: SIGKILL once a fifth of the subjects are journaled.
  const size_t first = KillPartWay(cohort, dir, journal, kSubjects, kSubjects / 5);
  ASSERT_FALSE(HasFailure());
  EXPECT_FALSE(std::filesystem::exists(out + "/summary.csv"));

  // Run 2: the same command resumes.
  const RunResult second = RunToEnd(cohort, dir.Path(""));
  ASSERT_EQ(second.code, 0) << second.err;
  EXPECT_NE(second.out.find("skipped        " + std::to_string(first)), std::string::npos) << second.out;
  const auto lines = JournalLines(journal);
  std::set<std::string> ids;
  size_t hits = 0;
  for (size_t i = 0; i < lines.size(); ++i) {
    EXPECT_EQ(lines[i]["status"], "ok");
    ids.insert(lines[i]["pseudonym"].get<std::string>());
    if (i >= first) hits += lines[i].value("cache", std::string()) == "hit";
  }
  // Every subject journaled exactly once: none was redone.
  EXPECT_EQ(ids.size(), static_cast<size_t>(kSubjects));
  EXPECT_EQ(lines.size(), static_cast<size_t>(kSubjects));
  // Only the items in flight at the kill (window 2) were computed by the
  // server but not journaled; they come back as cache hits, nothing else.
  EXPECT_LE(hits, 2u);
  // No temp files left behind.
  for (const auto& entry : std::filesystem::directory_iterator(out + "/subjects")) {
    EXPECT_EQ(entry.path().extension(), ".json") << entry.path();
  }

  // The summary equals per-subject identify calls, digit for digit.
  const auto summary = ReadCsv(Slurp(out + "/summary.csv"));
  ASSERT_EQ(summary.size(), static_cast<size_t>(kSubjects));
  for (int s = 0; s < kSubjects; ++s) {
    const auto& row = summary[s];
    ASSERT_EQ(row.at("status"), "ok");
    std::vector<std::string> args = {BALANCE_ID_BIN, "--grpc", server.grpc(), "--csv", "identify", "--estimator", "ols"};
    for (int k = 1; k <= kTrials; ++k) args.push_back(dir.Path(row.at("pseudonym") + "/trial" + std::to_string(k) + ".csv"));
    const RunResult single = RunToEnd(args, dir.Path(""));
    ASSERT_EQ(single.code, 0) << single.err;
    std::map<std::string, std::string> fields;
    for (const auto& r : ReadCsv(single.out)) fields[r.at("field")] = r.at("value");
    EXPECT_EQ(row.at("spectral_radius"), fields["diagnostics.spectral_radius"]);
    EXPECT_EQ(row.at("sample_count"), fields["diagnostics.sample_count"]);
    for (int i = 0; i < kChannels; ++i) {
      for (int j = 0; j < kChannels; ++j) {
        const std::string a = row.at("A_" + std::to_string(i + 1) + "_" + std::to_string(j + 1));
        ASSERT_EQ(a, fields["closed_loop[" + std::to_string(i) + "][" + std::to_string(j) + "]"]);
        // And near the simulated A: OLS SE <= sqrt(1 / (N lambda_min)) with
        // N = 45000 transitions and state variance >= 1: about 0.005; 0.03 is 6 SE.
        EXPECT_NEAR(std::stod(a), kA[i][j], 0.03) << row.at("pseudonym") << " A(" << i << "," << j << ")";
      }
    }
  }
}

// The same cohort command over REST (NDJSON ScoreCohort batches on two
// connections): killed and resumed like the gRPC run, every value of its
// summary equal, digit for digit, to a gRPC run of the same manifest.
TEST(CohortTest, RestBatchesResumeAndGiveTheGrpcSummary) {
  constexpr int kRestSubjects = 40;
  TempDir dir;
  ServerProcess server(dir.Path(""));
  ASSERT_TRUE(server.up()) << "balance-id-server did not start";
  const std::string manifest = WriteCohort(dir, kRestSubjects);
  const std::string rest_out = dir.Path("rest"), grpc_out = dir.Path("grpc");
  auto command = [&](const std::vector<std::string>& transport, const std::string& out) {
    std::vector<std::string> c = {BALANCE_ID_BIN};
    c.insert(c.end(), transport.begin(), transport.end());
    for (const char* a : {"cohort", "--estimator", "ols", "--window", "4", "--streams", "2", "--progress", "lines"}) {
      c.push_back(a);
    }
    for (const std::string& a : {std::string("--manifest"), manifest, std::string("--out"), out}) c.push_back(a);
    return c;
  };
  const auto rest = command({"--rest", server.rest()}, rest_out);
  const size_t first = KillPartWay(rest, dir, rest_out + "/journal.jsonl", kRestSubjects, kRestSubjects / 4);
  ASSERT_FALSE(HasFailure());
  const RunResult resumed = RunToEnd(rest, dir.Path(""));
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_NE(resumed.out.find("skipped        " + std::to_string(first)), std::string::npos) << resumed.out;
  EXPECT_EQ(JournalLines(rest_out + "/journal.jsonl").size(), static_cast<size_t>(kRestSubjects));

  const RunResult via_grpc = RunToEnd(command({"--grpc", server.grpc()}, grpc_out), dir.Path(""));
  ASSERT_EQ(via_grpc.code, 0) << via_grpc.err;
  auto rest_rows = ReadCsv(Slurp(rest_out + "/summary.csv"));
  auto grpc_rows = ReadCsv(Slurp(grpc_out + "/summary.csv"));
  ASSERT_EQ(rest_rows.size(), static_cast<size_t>(kRestSubjects));
  ASSERT_EQ(grpc_rows.size(), rest_rows.size());
  for (size_t i = 0; i < rest_rows.size(); ++i) {
    // The JSON items over REST and the binary ones over gRPC are one
    // request each: the gRPC run is all cache hits of the REST run.
    EXPECT_EQ(grpc_rows[i].at("cache"), "hit") << grpc_rows[i].at("pseudonym");
    rest_rows[i].erase("cache");
    grpc_rows[i].erase("cache");
    EXPECT_EQ(rest_rows[i], grpc_rows[i]) << "row " << i;
  }
}

// A REST cohort against a server that is not there: every subject left
// unfinished after the retries, exit code 3, nothing half-written.
TEST(CohortTest, RestWithoutAServerLeavesEverySubjectUnfinished) {
  TempDir dir;
  const std::string manifest = WriteCohort(dir, 2);
  const std::string out = dir.Path("out");
  const RunResult r = RunToEnd({BALANCE_ID_BIN, "--rest", "http://127.0.0.1:1", "--retries", "1", "cohort",
                                "--manifest", manifest, "--out", out, "--progress", "none"},
                               dir.Path(""));
  EXPECT_EQ(r.code, 3) << r.out << r.err;
  EXPECT_NE(r.out.find("unfinished     2"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("UNAVAILABLE"), std::string::npos) << r.err;
  for (const auto& entry : std::filesystem::directory_iterator(out + "/subjects")) {
    ADD_FAILURE() << "unexpected file " << entry.path();
  }
}

}  // namespace
}  // namespace balance::clients
