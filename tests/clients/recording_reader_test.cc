// The recording readers (table/BDS, Xsens, phone) against values computed
// independently in the test (istream parsing, closed forms), and their
// one-line errors: file, line, column, never a value.
#include "clients/io/recording_reader.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "clients/io/input_error.h"
#include "tests/clients/reader_test_util.h"

namespace balance::clients {
namespace {

using testing::ColumnByIstream;
using testing::TempDir;

const std::string kData = BID_SHARED_DATA;

std::string ErrorOf(const std::string& text, const RecordingReadOptions& options = {}) {
  try {
    ParseRecordingText(text, "rec.csv", options);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(RecordingReaderTest, TableWithUnitsConvertsToSiAndSelectsByName) {
  const std::string text =
      "time[s],Fz[N],COPx[cm],COPy (mm)\n"
      "0.01,660.5,1.5,-2.5\n"
      "0.02,661,1.25,-5\n"
      "0.03,661.5,1,-7.5\n";
  RecordingReadOptions options;
  options.columns = {"COPx", "COPy (mm)"};  // bare name, or name with unit
  const TextRecording r = ParseRecordingText(text, "rec.csv", options);
  EXPECT_EQ(r.channel_names, (std::vector<std::string>{"COPx", "COPy"}));
  EXPECT_EQ(r.channel_units, (std::vector<std::string>{"m", "m"}));
  // Mean step of 0.01..0.03; the steps differ from it by rounding only.
  EXPECT_NEAR(r.sample_period_s, 0.01, 1e-15);
  ASSERT_EQ(r.trials.size(), 1u);
  // Row-major, cm * 0.01 and mm * 0.001 (the products as the test computes them).
  const std::vector<double> expected = {1.5 * 0.01, -2.5 * 0.001, 1.25 * 0.01, -5 * 0.001,
                                        1 * 0.01,   -7.5 * 0.001};
  EXPECT_EQ(r.trials[0], expected);
}

TEST(RecordingReaderTest, SniffsTabSemicolonAndBlankDelimiters) {
  for (const std::string sep : {"\t", ";", "  "}) {
    const std::string text = "t[ms]" + sep + "q1[rad]" + sep + "q2[deg]\n0" + sep + "0.5" + sep + "90\n5" +
                             sep + "-0.25" + sep + "-180\n10" + sep + "1e-3" + sep + "+45\n";
    const TextRecording r = ParseRecordingText(text, "rec", {});
    EXPECT_DOUBLE_EQ(r.sample_period_s, 0.005) << "separator '" << sep << "'";
    ASSERT_EQ(r.trials[0].size(), 6u);
    EXPECT_EQ(r.trials[0][0], 0.5);
    EXPECT_EQ(r.trials[0][2], -0.25);
    EXPECT_EQ(r.trials[0][4], 1e-3);
    // deg -> rad: 90 deg = pi/2 to rounding (one multiplication, <= 1 ulp).
    EXPECT_NEAR(r.trials[0][1], M_PI / 2, 4e-16);
    EXPECT_NEAR(r.trials[0][5], M_PI / 4, 4e-16);
  }
}

TEST(RecordingReaderTest, BdsForcePlateFileMatchesIstreamParse) {
  const std::string path = kData + "/bds_santos2016/BDS00073.txt";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared BDS data not present";
  RecordingReadOptions options;
  options.columns = {"COPx", "COPy"};
  const TextRecording r = ReadRecordingFiles({path}, options);
  EXPECT_EQ(r.channel_units, (std::vector<std::string>{"m", "m"}));
  // The README: 6000 rows at 100 Hz, t = 0.01 ... 60.00 s.
  EXPECT_NEAR(r.sample_period_s, 0.01, 1e-12);
  const std::vector<double> copx = ColumnByIstream(path, 1, 7, '\t');
  const std::vector<double> copy = ColumnByIstream(path, 1, 8, '\t');
  ASSERT_EQ(copx.size(), 6000u);
  ASSERT_EQ(r.trials[0].size(), 2 * copx.size());
  // Both parsers round correctly, so the doubles are identical; the cm -> m
  // product is the same single multiplication.
  for (size_t t = 0; t < copx.size(); ++t) {
    ASSERT_EQ(r.trials[0][2 * t], copx[t] * 0.01) << "row " << t;
    ASSERT_EQ(r.trials[0][2 * t + 1], copy[t] * 0.01) << "row " << t;
  }
}

TEST(RecordingReaderTest, XsensExportMatchesIstreamParse) {
  const std::string path = kData + "/imu_xsens_l5_standing/12-1_lb.txt";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared Xsens data not present";
  RecordingReadOptions options;
  options.columns = {"Acc_X", "Gyr_Y"};
  const TextRecording r = ReadRecordingFiles({path}, options);  // format sniffed
  EXPECT_EQ(r.channel_units, (std::vector<std::string>{"m/s^2", "rad/s"}));
  EXPECT_DOUBLE_EQ(r.sample_period_s, 1.0 / 100.0);  // "Acquisition frequency: 100 Hz"
  const std::vector<double> acc = ColumnByIstream(path, 2, 1, '\t');
  const std::vector<double> gyr = ColumnByIstream(path, 2, 5, '\t');
  ASSERT_EQ(r.trials[0].size(), 2 * acc.size());
  for (size_t t = 0; t < acc.size(); ++t) {
    ASSERT_EQ(r.trials[0][2 * t], acc[t]);
    ASSERT_EQ(r.trials[0][2 * t + 1], gyr[t]);
  }
  // Default selection: every column but PacketCounter.
  EXPECT_EQ(ReadRecordingFiles({path}, {}).channel_count(), 9u);
}

TEST(RecordingReaderTest, XsensRealPacketLossIsFoundAndTheStandingSegmentReads) {
  // Trial 8-5 loses wireless packets during the walk: the counter goes
  // 1932 -> 1934 on file line 1936 (checked with awk); the standing
  // segment before gait start (831 samples, the data's README) is whole.
  const std::string path = kData + "/imu_xsens_l5_standing/8-5_lb.txt";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared Xsens data not present";
  try {
    ReadRecordingFiles({path}, {});
    FAIL() << "the packet loss was not detected";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              path + ": line 1936, column 'PacketCounter': PacketCounter does not step by one: "
                     "samples are missing or repeated");
  }
  RecordingReadOptions standing;
  standing.max_samples = 831;
  EXPECT_EQ(ReadRecordingFiles({path}, standing).trials[0].size(), 831u * 9);
}

TEST(RecordingReaderTest, XsensMissingSampleIsReportedAtItsLine) {
  const std::string path = kData + "/imu_xsens_l5_standing/12-1_lb.txt";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared Xsens data not present";
  // Drop data line 10 (file line 12) from a temporary copy.
  std::ifstream in(path);
  std::string text, line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (n != 12) text += line + "\n";
  }
  const std::string message = ErrorOf(text);
  EXPECT_NE(message.find("rec.csv: line 12, column 'PacketCounter'"), std::string::npos) << message;
  EXPECT_NE(message.find("samples are missing"), std::string::npos) << message;
}

TEST(RecordingReaderTest, PhoneCsvWithJitteredClock) {
  // Sensor-app layout: quoted headers with units in parentheses, a clock
  // that jitters by up to 4 % around 5 ms (the phone tolerance is 5 %).
  std::string text =
      "\"Time (s)\",\"Acceleration x (m/s^2)\",\"Acceleration y (m/s^2)\",\"Acceleration z (m/s^2)\","
      "\"Gyroscope x (rad/s)\"\n";
  std::vector<double> times;
  for (int k = 0; k < 200; ++k) {
    const double t = 0.005 * k + 0.0001 * ((k * 7) % 3 - 1);  // +-0.1 ms
    times.push_back(t);
    text += std::to_string(t) + "," + std::to_string(0.01 * k) + ",0.5,9.81," + std::to_string(-0.001 * k) + "\n";
  }
  const TextRecording r = ParseRecordingText(text, "phone.csv", {});
  EXPECT_EQ(r.channel_count(), 4u);
  EXPECT_EQ(r.channel_names[0], "Acceleration x");
  EXPECT_EQ(r.channel_units[3], "rad/s");
  // The period is the mean step (times as printed by std::to_string: 6 decimals).
  const double first = std::stod(std::to_string(times.front()));
  const double last = std::stod(std::to_string(times.back()));
  EXPECT_NEAR(r.sample_period_s, (last - first) / 199.0, 1e-15);
  // The same clock is a gap for the strict table tolerance (1e-3).
  RecordingReadOptions strict;
  strict.format = InputFormat::kTable;
  EXPECT_NE(ErrorOf(text, strict).find("a gap or jitter"), std::string::npos);
}

TEST(RecordingReaderTest, PhoneCsvNeedsUnits) {
  const std::string text = "Time (s),Acceleration x,Acceleration y (m/s^2)\n0,1,2\n0.01,1,2\n";
  const std::string message = ErrorOf(text);
  EXPECT_NE(message.find("rec.csv: line 1, column 'Acceleration x': the column has no unit"),
            std::string::npos) << message;
}

TEST(RecordingReaderTest, ErrorsNameFileLineAndColumnButNoValue) {
  const std::string header = "time[s],x[m],y[m]\n";
  struct Case {
    std::string text, expected;
    RecordingReadOptions options;
  };
  RecordingReadOptions want_z;
  want_z.columns = {"z"};
  const std::vector<Case> cases = {
      {header + "0,1,2\n0.01,1\n", "rec.csv: line 3: has 2 columns, the header has 3", {}},
      {header + "0,1,2\n0.01,1,2,3\n", "rec.csv: line 3: has more columns than the header (3)", {}},
      {header + "0,1,2\n0.01,1,7.5q\n", "rec.csv: line 3, column 'y[m]': is not a number", {}},
      {header + "0,1,2\n0.01,1,nan\n", "rec.csv: line 3, column 'y[m]': is not a finite number", {}},
      {header + "0,1,2\n0.02,1,2\n0.01,1,2\n", "rec.csv: line 4, column 'time[s]': time does not increase", {}},
      {header + "0,1,2\n0.01,1,2\n0.05,1,2\n0.06,1,2\n",
       "rec.csv: line 3, column 'time[s]': time step differs", {}},
      {"time,x[m]\n0,1\n1,2\n", "rec.csv: line 1, column 'time': the time column has no unit", {}},
      {header + "0,1,2\n", "rec.csv: line 1, column 'z': no such column (the header has: time[s], x[m], y[m])",
       want_z},
      {"x[m]\n1\n2\n", "rec.csv: no time column: give the sample period", {}},
  };
  for (const Case& c : cases) {
    const std::string message = ErrorOf(c.text, c.options);
    EXPECT_EQ(message.rfind(c.expected, 0), 0u) << "got: " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos);
    EXPECT_EQ(message.find("7.5"), std::string::npos) << "a sample value leaked: " << message;
  }
}

TEST(RecordingReaderTest, FilesAreTrialsOfOneRecording) {
  TempDir dir;
  const std::string a = dir.File("a.csv", "time[s],x[m]\n0,1\n0.5,2\n1,3\n");
  const std::string b = dir.File("b.csv", "time[s],x[m]\n0,4\n0.5,5\n");
  const std::string c = dir.File("c.csv", "time[s],x[m]\n0,4\n0.25,5\n");
  const TextRecording r = ReadRecordingFiles({a, b}, {});
  ASSERT_EQ(r.trials.size(), 2u);
  EXPECT_EQ(r.trials[1], (std::vector<double>{4, 5}));
  try {
    ReadRecordingFiles({a, c}, {});
    FAIL() << "different periods accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), c + ": has another sample period than " + a);
  }
  try {
    ReadRecordingFiles({dir.Path("missing.csv")}, {});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), dir.Path("missing.csv") + ": cannot open the file");
  }
}

}  // namespace
}  // namespace balance::clients
