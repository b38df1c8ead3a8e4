// balance-id report: the HTML page for three BDS trials from the real
// server, then the same page from a saved response without a server; the
// page is self-contained (no scripts, no external references) and, when
// Chromium is installed, renders offline to a screenshot with ink and a
// DOM that holds the key numbers (recomputed here from the file).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numeric>
#include <regex>
#include <sstream>

#include <nlohmann/json.hpp>

#include "tests/clients/process_util.h"
#include "tests/clients/reader_test_util.h"

namespace balance::clients {
namespace {

using testing::ColumnByIstream;
using testing::RunResult;
using testing::RunToEnd;
using testing::ServerProcess;
using testing::Slurp;
using testing::TempDir;

const std::string kBin = BALANCE_ID_BIN;
const std::string kData = BID_SHARED_DATA;
const std::string kPngInk = PNG_INK_SCRIPT;

std::string Bds(int n) { return kData + "/bds_santos2016/BDS000" + std::to_string(n) + ".txt"; }

std::string FindProgram(const std::vector<std::string>& names) {
  for (const std::string& n : names) {
    for (const char* dir : {"/usr/bin/", "/usr/local/bin/", "/bin/"}) {
      if (std::filesystem::exists(dir + n)) return dir + n;
    }
  }
  return "";
}

// RMS distance AP (cm) of one BDS file, by a second parser.
double RmsAp(const std::string& path) {
  const std::vector<double> ap = ColumnByIstream(path, 1, 7, '\t');
  const double mean = std::accumulate(ap.begin(), ap.end(), 0.0) / static_cast<double>(ap.size());
  double ss = 0;
  for (double v : ap) ss += (v - mean) * (v - mean);
  return std::sqrt(ss / static_cast<double>(ap.size()));
}

std::string G4(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

void ExpectSelfContained(const std::string& html) {
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find(" src="), std::string::npos);
  EXPECT_EQ(html.find(" href="), std::string::npos);
  // The only URL is the SVG namespace name, which is never fetched.
  const std::regex url("https?://");
  const std::regex ns("http://www\\.w3\\.org/2000/svg");
  EXPECT_EQ(std::distance(std::sregex_iterator(html.begin(), html.end(), url), std::sregex_iterator()),
            std::distance(std::sregex_iterator(html.begin(), html.end(), ns), std::sregex_iterator()));
}

TEST(ReportTest, BdsReportRendersOfflineWithTheNumbers) {
  if (!std::filesystem::exists(Bds(73))) GTEST_SKIP() << "BDS data absent";
  TempDir work;
  ServerProcess server(work.Path(""));
  ASSERT_TRUE(server.up());
  const std::vector<std::string> files = {Bds(73), Bds(74), Bds(75)};
  std::vector<std::string> args = {kBin, "--grpc", server.grpc(), "report", "--subject", "P07-EO-firm", "--out",
                                   work.Path("report.html")};
  args.insert(args.end(), files.begin(), files.end());
  const RunResult r = RunToEnd(args, work.Path(""));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string html = Slurp(work.Path("report.html"));
  ExpectSelfContained(html);
  EXPECT_EQ(std::count(html.begin(), html.end(), '\n') > 50, true);
  // Three trials: three trace charts and three stabilograms.
  size_t svgs = 0;
  for (size_t at = html.find("<svg"); at != std::string::npos; at = html.find("<svg", at + 1)) ++svgs;
  EXPECT_EQ(svgs, 6u);

  // The same page from a saved response, no server.
  args = {kBin, "--grpc", server.grpc(), "--json", "assess", "--return-states"};
  args.insert(args.end(), files.begin(), files.end());
  const RunResult j = RunToEnd(args, work.Path(""));
  ASSERT_EQ(j.code, 0) << j.err;
  std::ofstream(work.Path("response.json")) << j.out;
  const RunResult offline = RunToEnd({kBin, "--grpc", "127.0.0.1:1", "report", "--subject", "P07-EO-firm",
                                      "--response", work.Path("response.json"), "--out", work.Path("offline.html")},
                                     work.Path(""));
  ASSERT_EQ(offline.code, 0) << offline.err;
  const nlohmann::json response = nlohmann::json::parse(j.out);
  const double spectral_radius = response.at("identification").at("diagnostics").at("spectralRadius").get<double>();
  char radius[32];
  std::snprintf(radius, sizeof radius, "%.6g", spectral_radius);

  const std::string chromium = FindProgram({"chromium", "chromium-browser", "google-chrome"});
  if (chromium.empty()) GTEST_SKIP() << "chromium not installed: rendering not checked";
  const std::string url = "file://" + work.Path("report.html");
  const std::string profile = "--user-data-dir=" + work.Path("profile");
  const RunResult shot = RunToEnd({chromium, "--headless", "--no-sandbox", "--disable-gpu", profile,
                                   "--screenshot=" + work.Path("report.png"), "--window-size=1200,1600", url},
                                  work.Path(""));
  ASSERT_EQ(shot.code, 0) << shot.err;
  const std::string python = FindProgram({"python3"});
  ASSERT_FALSE(python.empty());
  const RunResult ink = RunToEnd({python, kPngInk, work.Path("report.png")}, work.Path(""));
  ASSERT_EQ(ink.code, 0) << ink.err;
  std::istringstream in(ink.out);
  long dark = 0, total = 0, x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  in >> dark >> total >> x0 >> y0 >> x1 >> y1;
  ASSERT_EQ(total, 1200L * 1600L);
  // Text, axes and six traces ink well over 1 % of the page; a blank or
  // unstyled error page inks far less, and the ink spans most of the width.
  EXPECT_GT(dark, total / 100) << ink.out;
  EXPECT_GT(x1 - x0, 600) << ink.out;

  for (const std::string& page : {url, "file://" + work.Path("offline.html")}) {
    const RunResult dom = RunToEnd({chromium, "--headless", "--no-sandbox", "--disable-gpu", profile, "--dump-dom", page},
                                   work.Path(""));
    ASSERT_EQ(dom.code, 0) << dom.err;
    EXPECT_NE(dom.out.find("Balance assessment: P07-EO-firm"), std::string::npos);
    for (int k : {73, 74, 75}) EXPECT_NE(dom.out.find(G4(RmsAp(Bds(k)))), std::string::npos) << k;
    EXPECT_NE(dom.out.find(radius), std::string::npos) << radius;
    EXPECT_NE(dom.out.find("Stabilogram"), std::string::npos);
  }
}

}  // namespace
}  // namespace balance::clients
