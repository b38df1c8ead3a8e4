// balance-id report: the HTML page for three BDS trials from the real
// server, then the same page from a saved response without a server; the
// page is self-contained (no scripts, no external references) and, when
// Chromium is installed, renders offline to a screenshot with ink and a
// DOM that holds the key numbers (recomputed here from the file). With
// push-recovery trials simulated here, the page adds the delayed-PD fits and
// the stability chart, checked against the simulation's truth and the
// closed-form (p*, d*).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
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

// Non-white pixels of a headless-Chromium screenshot of `url` and their
// bounding box (tests/clients/png_ink.py); total 0 when a step failed.
struct Ink {
  long dark = 0, total = 0, x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  std::string text;  ///< the script's output or the failure
};

Ink ScreenshotInk(const std::string& chromium, const std::string& profile, const std::string& url,
                  const std::string& png, int width, int height, const std::string& dir) {
  Ink ink;
  const RunResult shot = RunToEnd({chromium, "--headless", "--no-sandbox", "--disable-gpu", profile,
                                   "--screenshot=" + png,
                                   "--window-size=" + std::to_string(width) + "," + std::to_string(height), url},
                                  dir);
  const std::string python = FindProgram({"python3"});
  if (shot.code != 0 || python.empty()) {
    ink.text = "screenshot failed or no python3: " + shot.err;
    return ink;
  }
  const RunResult out = RunToEnd({python, kPngInk, png}, dir);
  ink.text = out.code == 0 ? out.out : out.err;
  if (out.code != 0) return ink;
  std::istringstream in(out.out);
  in >> ink.dark >> ink.total >> ink.x0 >> ink.y0 >> ink.x1 >> ink.y1;
  return ink;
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
  const Ink ink = ScreenshotInk(chromium, profile, url, work.Path("report.png"), 1200, 1600, work.Path(""));
  ASSERT_EQ(ink.total, 1200L * 1600L) << ink.text;
  // Text, axes and six traces ink well over 1 % of the page; a blank or
  // unstyled error page inks far less, and the ink spans most of the width.
  EXPECT_GT(ink.dark, ink.total / 100) << ink.text;
  EXPECT_GT(ink.x1 - ink.x0, 600) << ink.text;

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

// theta'' = a theta - p theta(t - tau) - d theta'(t - tau) + u(t) (Zelei et al.
// 2021, eq. 3, with a push u = sin^2(pi t / 0.3 s) on [0, 0.3 s]), at rest
// before the push; RK4 with h = 1/2400 s (tau a multiple of h) and the
// delayed state between stored steps by cubic Hermite interpolation (local
// error O(h^4)). Sampled at 120 Hz from t = -1 s to 20 s and scaled to a
// 3.87 deg peak (Zelei et al.'s mean excursion; the model is linear).
std::vector<double> SimulatedPush(double a, double p, double d, double tau) {
  const double h = 1.0 / 2400.0;
  const int lag = static_cast<int>(std::lround(tau / h));
  const int pre = 2400, steps = 2400 * 21;  // from t = -1 s
  std::vector<double> th(steps + 1, 0.0), om(steps + 1, 0.0), al(steps + 1, 0.0);
  const auto push = [](double t) { return t >= 0 && t <= 0.3 ? std::pow(std::sin(M_PI * t / 0.3), 2) : 0.0; };
  // Delayed (theta, omega) at step k - lag + half (half in {0, 0.5, 1}).
  const auto delayed = [&](int k, double half, double* t_out, double* w_out) {
    const int i = k - lag;
    if (i < 0) {
      *t_out = *w_out = 0.0;
      return;
    }
    if (half == 0.0 || half == 1.0) {
      *t_out = th[i + static_cast<int>(half)];
      *w_out = om[i + static_cast<int>(half)];
      return;
    }
    *t_out = 0.5 * (th[i] + th[i + 1]) + h * (om[i] - om[i + 1]) / 8.0;
    *w_out = 0.5 * (om[i] + om[i + 1]) + h * (al[i] - al[i + 1]) / 8.0;
  };
  const auto accel = [&](double t, double theta, int k, double half) {
    double td, wd;
    delayed(k, half, &td, &wd);
    return a * theta - p * td - d * wd + push(t);
  };
  for (int k = 0; k < steps; ++k) {
    const double t = (k - pre) * h;
    al[k] = accel(t, th[k], k, 0.0);
    const double k1t = om[k], k1w = al[k];
    const double k2t = om[k] + 0.5 * h * k1w, k2w = accel(t + 0.5 * h, th[k] + 0.5 * h * k1t, k, 0.5);
    const double k3t = om[k] + 0.5 * h * k2w, k3w = accel(t + 0.5 * h, th[k] + 0.5 * h * k2t, k, 0.5);
    const double k4t = om[k] + h * k3w, k4w = accel(t + h, th[k] + h * k3t, k, 1.0);
    th[k + 1] = th[k] + h / 6.0 * (k1t + 2 * k2t + 2 * k3t + k4t);
    om[k + 1] = om[k] + h / 6.0 * (k1w + 2 * k2w + 2 * k3w + k4w);
  }
  std::vector<double> out;
  double peak = 0;
  for (int k = 0; k <= steps; k += 20) {
    out.push_back(th[k]);
    peak = std::max(peak, std::fabs(th[k]));
  }
  for (double& v : out) v *= 3.87 * M_PI / 180.0 / peak;
  return out;
}

void WriteTiltCsv(const std::string& path, const std::vector<double>& tilt) {
  std::ofstream f(path);
  f << "time[s],tilt[rad]\n";
  char row[64];
  for (size_t k = 0; k < tilt.size(); ++k) {
    std::snprintf(row, sizeof row, "%.17g,%.17g\n", static_cast<double>(k) / 120.0, tilt[k]);
    f << row;
  }
}

// The first two numbers after `label` in the page text ("p, d" cells).
std::pair<double, double> PairAfter(const std::string& text, const std::string& label) {
  const size_t at = text.find(label);
  if (at == std::string::npos) return {NAN, NAN};
  std::smatch m;
  const std::string rest = text.substr(at + label.size(), 400);
  if (!std::regex_search(rest, m, std::regex("([0-9.]+), ([0-9.]+)"))) return {NAN, NAN};
  return {std::stod(m[1]), std::stod(m[2])};
}

TEST(ReportTest, PushTrialsAddTheDelayedPdChartWithTheFits) {
  if (!std::filesystem::exists(Bds(73))) GTEST_SKIP() << "BDS data absent";
  TempDir work;
  ServerProcess server(work.Path(""));
  ASSERT_TRUE(server.up());
  const double a = 0.75;  // s^-2, a subject of Zelei et al.'s size (eq. 4)
  // Near the paper's Table 1 means, two delays.
  const double truth[2][3] = {{5.4, 3.6, 0.20}, {6.0, 3.9, 0.15}};
  std::vector<std::string> push;
  for (int i = 0; i < 2; ++i) {
    push.push_back(work.Path("push" + std::to_string(i + 1) + ".csv"));
    WriteTiltCsv(push.back(), SimulatedPush(a, truth[i][0], truth[i][1], truth[i][2]));
  }
  std::vector<std::string> args = {kBin, "--grpc", server.grpc(), "report", "--subject", "P07-push", "--out",
                                   work.Path("push.html"), Bds(73), "--push-a-per-s2", "0.75", "--push"};
  args.insert(args.end(), push.begin(), push.end());
  const RunResult r = RunToEnd(args, work.Path(""));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string html = Slurp(work.Path("push.html"));
  ExpectSelfContained(html);
  // The sway charts of one trial and the stability chart, with ticks, the
  // gamma_1 shading and a label box per mark (2 trials, p*, p^, mean).
  size_t svgs = 0;
  for (size_t at = html.find("<svg"); at != std::string::npos; at = html.find("<svg", at + 1)) ++svgs;
  EXPECT_EQ(svgs, 3u);
  EXPECT_NE(html.find("class=\"shading\""), std::string::npos);
  EXPECT_NE(html.find("class=\"x-tick\""), std::string::npos);
  size_t label_boxes = 0;
  for (size_t at = html.find("class=\"label-box\""); at != std::string::npos; at = html.find("class=\"label-box\"", at + 1)) {
    ++label_boxes;
  }
  EXPECT_EQ(label_boxes, 5u);

  const std::string chromium = FindProgram({"chromium", "chromium-browser", "google-chrome"});
  if (chromium.empty()) GTEST_SKIP() << "chromium not installed: rendering not checked";
  const std::string url = "file://" + work.Path("push.html");
  const std::string profile = "--user-data-dir=" + work.Path("profile");
  const RunResult dom = RunToEnd({chromium, "--headless", "--no-sandbox", "--disable-gpu", profile, "--dump-dom", url},
                                 work.Path(""));
  ASSERT_EQ(dom.code, 0) << dom.err;
  const std::string& text = dom.out;
  ASSERT_NE(text.find("Push recovery: delayed PD control"), std::string::npos);
  // Fitted p, d of each trial within 2 % of the simulation's truth and tau
  // within 5 ms: noise-free data, so only the Savitzky-Golay derivative error
  // of the fit's first stage remains (the e2e acceptance of FitDelayedPd).
  double tau_sum = 0;
  for (int i = 0; i < 2; ++i) {
    SCOPED_TRACE(i);
    const std::string row = "<td>push" + std::to_string(i + 1) + ".csv</td>";
    const size_t at = text.find(row);
    ASSERT_NE(at, std::string::npos);
    std::smatch m;
    const std::string rest = text.substr(at, 600);
    ASSERT_TRUE(std::regex_search(
        rest, m, std::regex("<td class=\"n\">([0-9.]+)</td><td class=\"n\">([0-9.]+)</td><td class=\"n\">([0-9.]+)</td>")));
    const double tau = std::stod(m[1]), p = std::stod(m[2]), d = std::stod(m[3]);
    EXPECT_NEAR(tau, truth[i][2], 0.005);
    EXPECT_NEAR(p, truth[i][0], 0.02 * truth[i][0]);
    EXPECT_NEAR(d, truth[i][1], 0.02 * truth[i][1]);
    tau_sum += tau;
  }
  // (p*, d*) at the mean delay from the triple root lambda = gamma* =
  // (-2 + sqrt(2 + a tau^2)) / tau of D = lambda^2 - a + (p + d lambda)
  // e^{-lambda tau}: D = D' = D'' = 0 give d = (tau (a - l^2) - 2 l) e^{l tau}
  // and p = (a - l^2) e^{l tau} - d l. The page prints 4 digits of the fitted
  // delays' mean, so compare to 2e-3 relative.
  const double tau = tau_sum / 2, l = (-2 + std::sqrt(2 + a * tau * tau)) / tau;
  const double d_star = (tau * (a - l * l) - 2 * l) * std::exp(l * tau);
  const double p_star = (a - l * l) * std::exp(l * tau) - d_star * l;
  const auto [p_shown, d_shown] = PairAfter(text, "fastest decay (p*, d*)</td>");
  EXPECT_NEAR(p_shown, p_star, 2e-3 * p_star);
  EXPECT_NEAR(d_shown, d_star, 2e-3 * d_star);
  const auto [p_hat, d_hat] = PairAfter(text, "(p\u0302, d\u0302)</td>");
  EXPECT_GT(p_hat, 0);
  EXPECT_GT(d_hat, 0);

  // The page renders: the stability chart at the bottom inks the screenshot.
  const Ink ink = ScreenshotInk(chromium, profile, url, work.Path("push.png"), 1100, 2600, work.Path(""));
  ASSERT_EQ(ink.total, 1100L * 2600L) << ink.text;
  EXPECT_GT(ink.dark, ink.total / 100) << ink.text;
  EXPECT_GT(ink.y1 - ink.y0, 1500) << ink.text;
}

}  // namespace
}  // namespace balance::clients
