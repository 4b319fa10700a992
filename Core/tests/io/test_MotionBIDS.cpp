// SPDX-License-Identifier: BSD-3-Clause
// Motion-BIDS reader and writer. Expected values are the numbers typed into the
// fixtures in Testing/Data/motionbids/ (or into the files written below), with
// the unit factors from their definitions (1 g = 9.80665 m/s^2, 1 deg = pi/180 rad).
#include "imu/io/MotionBIDS.h"

#include "ChildProcess.h"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <limits>
#include <random>
#include <set>
#include <sstream>

#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace
{

constexpr double kDegToRad = 0.017453292519943295;

const std::string kFixtures = std::string(IMU_SOURCE_DIR) + "/Testing/Data/motionbids/ds1";
const std::string kImuMotion =
  kFixtures + "/sub-01/motion/sub-01_task-walk_tracksys-imu_motion.tsv";
const std::string kImuChannels =
  kFixtures + "/sub-01/motion/sub-01_task-walk_tracksys-imu_channels.tsv";
const std::string kOpticalMotion =
  kFixtures + "/sub-01/motion/sub-01_task-walk_tracksys-optical_motion.tsv";

std::string slurp(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void spit(const fs::path& path, const std::string& text)
{
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

/// A fresh temporary folder, removed at the end of the test.
class TempDir
{
public:
  TempDir()
  {
    std::random_device rd;
    this->Path =
      fs::temp_directory_path() / ("imu_bids_" + std::to_string(rd()) + "_" + std::to_string(rd()));
    fs::create_directories(this->Path);
  }
  ~TempDir()
  {
    std::error_code ec;
    fs::remove_all(this->Path, ec);
  }
  const fs::path& path() const { return this->Path; }

private:
  fs::path Path;
};

/// A small valid recording (2 channels, 3 rows) written into a folder, to be
/// broken one way or another by the error tests.
struct MiniRecording
{
  std::string channels = "name\tcomponent\ttype\ttracked_point\tunits\tsampling_frequency\n"
                         "pelvis_ACCEL_x\tx\tACCEL\tpelvis\tm/s^2\t50\n"
                         "pelvis_ACCEL_y\ty\tACCEL\tpelvis\tm/s^2\t50\n";
  std::string motion = "1\t2\n3\t4\n5\t6\n";
  std::string json = "{\n  \"TaskName\": \"t\",\n  \"SamplingFrequency\": 50\n}\n";

  std::string write(const fs::path& dir) const
  {
    const std::string stem = (dir / "sub-01_task-t_tracksys-imu_").string();
    spit(stem + "channels.tsv", this->channels);
    spit(stem + "motion.tsv", this->motion);
    spit(stem + "motion.json", this->json);
    return stem + "motion.tsv";
  }
};

/// Reads `path` expecting an Error; returns it.
imu::bids::Error expectError(const std::string& path)
{
  try
  {
    imu::bids::read(path);
  }
  catch (const imu::bids::Error& e)
  {
    return e;
  }
  ADD_FAILURE() << "no imu::bids::Error for " << path;
  return imu::bids::Error("", 0, 0, "");
}

bool sameBits(double a, double b)
{
  return std::memcmp(&a, &b, sizeof(double)) == 0;
}

} // namespace

// ---------------------------------------------------------------------------
// Reading the hand-written fixtures

TEST(MotionBIDS, ReadsImuFixture)
{
  const imu::SignalTable t = imu::bids::read(kImuMotion);
  ASSERT_EQ(t.rows(), 4u);
  // No LATENCY channel: time = i / 100 Hz (inherited SamplingFrequency).
  EXPECT_EQ(t.samplingFrequency, 100.0);
  EXPECT_EQ(t.time[0], 0.0);
  EXPECT_DOUBLE_EQ(t.time[1], 0.01);
  EXPECT_DOUBLE_EQ(t.time[3], 0.03);
  ASSERT_EQ(t.signals.size(), 5u);
  EXPECT_EQ(t.signals[0].name(), "pelvis_ACCEL");
  EXPECT_EQ(t.signals[4].name(), "foot_left_ACCEL");

  const imu::Signal* acc = t.find("pelvis_ACCEL");
  ASSERT_NE(acc, nullptr);
  EXPECT_EQ(acc->unit, "m/s^2");
  EXPECT_EQ(acc->componentNames, (std::vector<std::string>{ "x", "y", "z" }));
  EXPECT_EQ(acc->at(0, 0), 0.1); // m/s^2 stays bit-identical
  EXPECT_EQ(acc->at(3, 2), 9.82);
  EXPECT_TRUE(std::isnan(acc->at(2, 1)));

  const imu::Signal* gyr = t.find("pelvis_GYRO");
  ASSERT_NE(gyr, nullptr);
  EXPECT_EQ(gyr->unit, "rad/s");
  EXPECT_DOUBLE_EQ(gyr->at(0, 0), 90 * kDegToRad);
  EXPECT_DOUBLE_EQ(gyr->at(1, 0), 3.141592653589793);
  EXPECT_DOUBLE_EQ(gyr->at(0, 2), -45 * kDegToRad);
  EXPECT_DOUBLE_EQ(gyr->at(3, 1), 30 * kDegToRad);

  const imu::Signal* mag = t.find("pelvis_MAGN");
  ASSERT_NE(mag, nullptr);
  EXPECT_EQ(mag->unit, "uT"); // the file says µT
  EXPECT_EQ(mag->at(0, 1), -3.25);

  // Quaternions stored quat_x, quat_y, quat_z, quat_w in the file -> w, x, y, z.
  const imu::Signal* q = t.find("pelvis_ORNT");
  ASSERT_NE(q, nullptr);
  EXPECT_EQ(q->componentNames, (std::vector<std::string>{ "w", "x", "y", "z" }));
  EXPECT_EQ(q->at(0, 0), 1.0);
  EXPECT_EQ(q->at(0, 1), 0.0);
  EXPECT_EQ(q->at(2, 0), 0.70710678);
  EXPECT_EQ(q->at(2, 1), 0.0);
  EXPECT_EQ(q->at(2, 2), 0.70710678);
  EXPECT_EQ(q->at(3, 0), 0.8);
  EXPECT_EQ(q->at(3, 3), 0.6);

  // g -> m/s^2 with standard gravity.
  const imu::Signal* foot = t.find("foot_left_ACCEL");
  ASSERT_NE(foot, nullptr);
  EXPECT_EQ(foot->unit, "m/s^2");
  EXPECT_DOUBLE_EQ(foot->at(0, 2), 9.80665);
  EXPECT_DOUBLE_EQ(foot->at(1, 2), 1.125 * 9.80665);
  EXPECT_DOUBLE_EQ(foot->at(2, 2), -19.6133);
  EXPECT_DOUBLE_EQ(foot->at(2, 0), 0.0980665);
  EXPECT_TRUE(std::isnan(foot->at(2, 1)));

  // n/a counted per channel.
  EXPECT_EQ(t.missingPerChannel.size(), 2u);
  EXPECT_EQ(t.missingPerChannel.at("pelvis_ACCEL_y"), 1);
  EXPECT_EQ(t.missingPerChannel.at("foot_left_ACCEL_y"), 1);

  // Sidecar inheritance: the root json gives TaskName, Manufacturer and the
  // sampling frequency; the subject's json overrides TrackingSystemName.
  EXPECT_EQ(t.metadata.at("TaskName"), "walk");
  EXPECT_EQ(t.metadata.at("Manufacturer"), "Xsens");
  EXPECT_EQ(t.metadata.at("TrackingSystemName"), "Xsens MVN Awinda");
  EXPECT_EQ(t.metadata.at("ManufacturersModelName"), "MTw Awinda");
  EXPECT_EQ(t.metadata.at("RecordingDuration"), "0.04");
  EXPECT_EQ(t.metadata.at("ACCELChannelCount"), "6");
  EXPECT_EQ(t.metadata.count("SamplingFrequency"), 0u);
  EXPECT_EQ(t.metadata.at("SourceFile"), kImuMotion);
}

TEST(MotionBIDS, ReadsThroughTheChannelsFile)
{
  const imu::SignalTable a = imu::bids::read(kImuMotion);
  const imu::SignalTable b = imu::bids::read(kImuChannels);
  ASSERT_EQ(a.signals.size(), b.signals.size());
  for (std::size_t i = 0; i < a.signals.size(); ++i)
  {
    ASSERT_EQ(a.signals[i].values.size(), b.signals[i].values.size());
    for (std::size_t k = 0; k < a.signals[i].values.size(); ++k)
    {
      EXPECT_TRUE(sameBits(a.signals[i].values[k], b.signals[i].values[k]));
    }
  }
  EXPECT_EQ(b.metadata.at("SourceFile"), kImuMotion);
}

TEST(MotionBIDS, RecordingKeepsRawChannels)
{
  const imu::bids::Recording r = imu::bids::readRecording(kImuMotion);
  ASSERT_EQ(r.channels.size(), 16u);
  EXPECT_FALSE(r.hadHeaderRow);
  EXPECT_EQ(r.rows, 4u);
  EXPECT_EQ(r.channelsPath, kImuChannels);
  ASSERT_EQ(r.sidecarPaths.size(), 2u); // nearest first
  EXPECT_EQ(fs::path(r.sidecarPaths[0]).filename(), "sub-01_task-walk_tracksys-imu_motion.json");
  EXPECT_EQ(fs::path(r.sidecarPaths[1]).filename(), "task-walk_tracksys-imu_motion.json");
  const imu::bids::Channel& g = r.channels[3];
  EXPECT_EQ(g.name, "pelvis_GYRO_x");
  EXPECT_EQ(g.units, "deg/s");
  EXPECT_EQ(g.values[1], 180.0); // raw, in the file's unit
  EXPECT_EQ(g.samplingFrequency, 100.0);
  EXPECT_EQ(g.line, 5u);
  EXPECT_EQ(g.extra.at("placement"), "pelvis strap");
  EXPECT_EQ(r.entities.at("sub"), "01");
  EXPECT_EQ(r.entities.at("tracksys"), "imu");
  EXPECT_EQ(r.channels[1].missing, 1);
}

TEST(MotionBIDS, OpticalWithHeaderRowLatencyAndInheritedChannels)
{
  const imu::bids::Recording r = imu::bids::readRecording(kOpticalMotion);
  EXPECT_TRUE(r.hadHeaderRow);
  EXPECT_EQ(fs::path(r.channelsPath).filename(), "sub-01_task-walk_tracksys-optical_channels.tsv");
  EXPECT_EQ(fs::path(r.channelsPath).parent_path().filename(), "sub-01"); // inherited from above

  const imu::SignalTable t = imu::bids::toSignalTable(r);
  EXPECT_TRUE(std::isnan(t.samplingFrequency)); // "n/a": irregular
  ASSERT_EQ(t.rows(), 4u);
  // LATENCY in ms becomes the time column in s.
  EXPECT_EQ(t.time[0], 0.0);
  EXPECT_DOUBLE_EQ(t.time[1], 0.0085);
  EXPECT_DOUBLE_EQ(t.time[2], 0.01675);
  EXPECT_DOUBLE_EQ(t.time[3], 0.025);
  ASSERT_EQ(t.signals.size(), 1u); // the LATENCY channel is the time, not a signal
  const imu::Signal& pos = t.signals[0];
  EXPECT_EQ(pos.name(), "heel_left_POS");
  EXPECT_EQ(pos.unit, "m");
  EXPECT_DOUBLE_EQ(pos.at(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(pos.at(1, 0), 1.0015);
  EXPECT_DOUBLE_EQ(pos.at(0, 1), -0.2505);
  EXPECT_DOUBLE_EQ(pos.at(3, 2), 0.0125);
  EXPECT_TRUE(std::isnan(pos.at(2, 0)) && std::isnan(pos.at(2, 1)) && std::isnan(pos.at(2, 2)));
  EXPECT_EQ(t.missingPerChannel.at("heel_left_POS_z"), 1);
  EXPECT_EQ(t.metadata.at("TrackingSystemName"), "Vicon Vero");
}

TEST(MotionBIDS, CrLfAndOneComponentSignals)
{
  TempDir tmp;
  MiniRecording m;
  m.channels = "name\tcomponent\ttype\ttracked_point\tunits\r\n"
               "knee_left_JNTANG\tn/a\tJNTANG\tknee_left\trad\r\n"
               "EMG1\tn/a\tMISC\tn/a\tmV\r\n"
               "EMG2\tn/a\tMISC\tn/a\tmV\r\n";
  m.motion = "1\t0.5\t-0.5\r\nn/a\t+2\t1e-3\r\n";
  const imu::SignalTable t = imu::bids::read(m.write(tmp.path()));
  ASSERT_EQ(t.rows(), 2u);
  EXPECT_DOUBLE_EQ(t.time[1], 0.02);
  const imu::Signal* k = t.find("knee_left_JNTANG");
  ASSERT_NE(k, nullptr);
  EXPECT_EQ(k->components(), 1);
  EXPECT_EQ(k->unit, "deg");
  EXPECT_DOUBLE_EQ(k->at(0, 0), 57.295779513082323);
  EXPECT_TRUE(std::isnan(k->at(1, 0)));
  // Channels without tracked point and component are kept as one MISC signal.
  const imu::Signal* misc = t.find("MISC");
  ASSERT_NE(misc, nullptr);
  EXPECT_EQ(misc->componentNames, (std::vector<std::string>{ "EMG1", "EMG2" }));
  EXPECT_EQ(misc->unit, "mV");
  EXPECT_EQ(misc->at(1, 0), 2.0);
  EXPECT_EQ(misc->at(1, 1), 0.001);
}

TEST(MotionBIDS, ProgressIsReported)
{
  std::vector<double> seen;
  imu::bids::read(kImuMotion, [&](double f) { seen.push_back(f); });
  ASSERT_GE(seen.size(), 2u);
  EXPECT_EQ(seen.front(), 0.0);
  EXPECT_EQ(seen.back(), 1.0);
  for (std::size_t i = 1; i < seen.size(); ++i)
  {
    EXPECT_GE(seen[i], seen[i - 1]);
  }
}

// ---------------------------------------------------------------------------
// Bad input: every error names file, line and column

TEST(MotionBIDSErrors, MissingChannelsFileNamesTheExpectedPath)
{
  TempDir tmp;
  const std::string motion = MiniRecording().write(tmp.path());
  fs::remove(tmp.path() / "sub-01_task-t_tracksys-imu_channels.tsv");
  const auto e = expectError(motion);
  EXPECT_EQ(e.file(), motion);
  EXPECT_NE(
    std::string(e.what()).find((tmp.path() / "sub-01_task-t_tracksys-imu_channels.tsv").string()),
    std::string::npos)
    << e.what();
}

TEST(MotionBIDSErrors, MissingSidecarAndMissingData)
{
  TempDir tmp;
  const std::string motion = MiniRecording().write(tmp.path());
  fs::remove(tmp.path() / "sub-01_task-t_tracksys-imu_motion.json");
  auto e = expectError(motion);
  EXPECT_NE(
    std::string(e.what()).find("sub-01_task-t_tracksys-imu_motion.json"), std::string::npos);
  MiniRecording().write(tmp.path());
  fs::remove(motion);
  e = expectError((tmp.path() / "sub-01_task-t_tracksys-imu_channels.tsv").string());
  EXPECT_NE(std::string(e.what()).find(motion), std::string::npos) << e.what();
}

TEST(MotionBIDSErrors, ColumnCountDiffersFromChannelCount)
{
  TempDir tmp;
  MiniRecording m;
  m.motion = "1\t2\n3\t4\t5\n5\t6\n";
  const auto e = expectError(m.write(tmp.path()));
  EXPECT_EQ(fs::path(e.file()).filename(), "sub-01_task-t_tracksys-imu_motion.tsv");
  EXPECT_EQ(e.line(), 2u);
  EXPECT_EQ(e.column(), 0u);
  EXPECT_EQ(
    std::string(e.what()).rfind("sub-01_task-t_tracksys-imu_motion.tsv:2: row has 3 columns", 0),
    0u)
    << e.what();
}

TEST(MotionBIDSErrors, NonNumericCell)
{
  TempDir tmp;
  MiniRecording m;
  m.motion = "1\t2\n3\t4\n5\tabc\n";
  const auto e = expectError(m.write(tmp.path()));
  EXPECT_EQ(e.line(), 3u);
  EXPECT_EQ(e.column(), 2u);
  EXPECT_STREQ(e.what(),
    "sub-01_task-t_tracksys-imu_motion.tsv:3:2: non-numeric value 'abc' (channel pelvis_ACCEL_y)");
  // Numbers with trailing garbage, commas as decimal separator and empty cells are rejected too.
  for (const char* bad : { "1\t2x\n", "1\t2,5\n", "1\t\n", "1\t--2\n", "1\t+-2\n" })
  {
    m.motion = bad;
    const auto e2 = expectError(m.write(tmp.path()));
    EXPECT_EQ(e2.line(), 1u) << bad;
    EXPECT_EQ(e2.column(), 2u) << bad;
  }
}

TEST(MotionBIDSErrors, InconsistentSamplingFrequency)
{
  TempDir tmp;
  MiniRecording m;
  m.channels = "name\tcomponent\ttype\ttracked_point\tunits\tsampling_frequency\n"
               "pelvis_ACCEL_x\tx\tACCEL\tpelvis\tm/s^2\t50\n"
               "pelvis_ACCEL_y\ty\tACCEL\tpelvis\tm/s^2\t60\n";
  const auto e = expectError(m.write(tmp.path()));
  EXPECT_EQ(fs::path(e.file()).filename(), "sub-01_task-t_tracksys-imu_channels.tsv");
  EXPECT_EQ(e.line(), 3u);
  EXPECT_EQ(e.column(), 6u);
  EXPECT_NE(std::string(e.what()).find(
              "differs from SamplingFrequency 50 in sub-01_task-t_tracksys-imu_motion.json"),
    std::string::npos)
    << e.what();
  // A sidecar SamplingFrequency that is neither a number nor "n/a".
  m = MiniRecording();
  m.json = "{\n  \"TaskName\": \"t\",\n  \"SamplingFrequency\": \"fast\"\n}\n";
  const auto e2 = expectError(m.write(tmp.path()));
  EXPECT_EQ(fs::path(e2.file()).filename(), "sub-01_task-t_tracksys-imu_motion.json");
  EXPECT_EQ(e2.line(), 3u);
  EXPECT_EQ(e2.column(), 3u);
}

TEST(MotionBIDSErrors, EmptyFiles)
{
  TempDir tmp;
  MiniRecording m;
  m.motion = "";
  auto e = expectError(m.write(tmp.path()));
  EXPECT_EQ(fs::path(e.file()).filename(), "sub-01_task-t_tracksys-imu_motion.tsv");
  EXPECT_EQ(e.line(), 1u);
  EXPECT_NE(std::string(e.what()).find("empty file"), std::string::npos);
  m = MiniRecording();
  m.channels = "\n\n";
  e = expectError(m.write(tmp.path()));
  EXPECT_EQ(fs::path(e.file()).filename(), "sub-01_task-t_tracksys-imu_channels.tsv");
  EXPECT_EQ(e.line(), 1u);
  m = MiniRecording();
  m.json = "";
  e = expectError(m.write(tmp.path()));
  EXPECT_EQ(fs::path(e.file()).filename(), "sub-01_task-t_tracksys-imu_motion.json");
  m = MiniRecording();
  m.motion = "pelvis_ACCEL_x\tpelvis_ACCEL_y\n"; // a header row and no samples
  e = expectError(m.write(tmp.path()));
  EXPECT_EQ(e.line(), 2u);
}

TEST(MotionBIDSErrors, UnknownUnitNamesTheChannel)
{
  TempDir tmp;
  MiniRecording m;
  m.channels = "name\tcomponent\ttype\ttracked_point\tunits\n"
               "pelvis_ACCEL_x\tx\tACCEL\tpelvis\tm/s^2\n"
               "pelvis_ACCEL_y\ty\tACCEL\tpelvis\tfurlong/fortnight\n";
  const auto e = expectError(m.write(tmp.path()));
  EXPECT_EQ(fs::path(e.file()).filename(), "sub-01_task-t_tracksys-imu_channels.tsv");
  EXPECT_EQ(e.line(), 3u);
  EXPECT_EQ(e.column(), 5u);
  EXPECT_NE(std::string(e.what()).find("channel pelvis_ACCEL_y"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("'furlong/fortnight'"), std::string::npos) << e.what();
}

TEST(MotionBIDSErrors, MissingRequiredColumn)
{
  TempDir tmp;
  MiniRecording m;
  m.channels = "name\tcomponent\ttype\ttracked_point\n"
               "pelvis_ACCEL_x\tx\tACCEL\tpelvis\n"
               "pelvis_ACCEL_y\ty\tACCEL\tpelvis\n";
  const auto e = expectError(m.write(tmp.path()));
  EXPECT_EQ(fs::path(e.file()).filename(), "sub-01_task-t_tracksys-imu_channels.tsv");
  EXPECT_EQ(e.line(), 1u);
  EXPECT_STREQ(
    e.what(), "sub-01_task-t_tracksys-imu_channels.tsv:1: missing required column 'units'");
}

TEST(MotionBIDSErrors, RaggedChannelsRow)
{
  TempDir tmp;
  MiniRecording m;
  m.channels = "name\tcomponent\ttype\ttracked_point\tunits\n"
               "pelvis_ACCEL_x\tx\tACCEL\tpelvis\tm/s^2\n"
               "pelvis_ACCEL_y\ty\tACCEL\tpelvis\n";
  const auto e = expectError(m.write(tmp.path()));
  EXPECT_EQ(e.line(), 3u);
  EXPECT_NE(
    std::string(e.what()).find("row has 4 columns, the header row has 5"), std::string::npos);
}

TEST(MotionBIDSErrors, DuplicatePointTypeComponent)
{
  TempDir tmp;
  MiniRecording m;
  m.channels = "name\tcomponent\ttype\ttracked_point\tunits\n"
               "pelvis_ACCEL_x\tx\tACCEL\tpelvis\tm/s^2\n"
               "pelvis_ACCEL_x2\tx\tACCEL\tpelvis\tm/s^2\n";
  const auto e = expectError(m.write(tmp.path()));
  EXPECT_EQ(fs::path(e.file()).filename(), "sub-01_task-t_tracksys-imu_channels.tsv");
  EXPECT_EQ(e.line(), 3u);
  EXPECT_EQ(e.column(), 2u);
  EXPECT_NE(std::string(e.what()).find("also on line 2"), std::string::npos) << e.what();
  // Duplicate names too.
  m.channels = "name\tcomponent\ttype\ttracked_point\tunits\n"
               "a\tx\tACCEL\tpelvis\tm/s^2\n"
               "a\ty\tACCEL\tpelvis\tm/s^2\n";
  const auto e2 = expectError(m.write(tmp.path()));
  EXPECT_EQ(e2.line(), 3u);
  EXPECT_EQ(e2.column(), 1u);
}

TEST(MotionBIDSErrors, InvalidJsonAndHeaderMismatch)
{
  TempDir tmp;
  MiniRecording m;
  m.json = "{\n  \"TaskName\": \"t\",\n  \"SamplingFrequency\": 50,,\n}\n";
  auto e = expectError(m.write(tmp.path()));
  EXPECT_EQ(fs::path(e.file()).filename(), "sub-01_task-t_tracksys-imu_motion.json");
  EXPECT_EQ(e.line(), 3u);
  EXPECT_EQ(e.column(), 27u);
  m = MiniRecording();
  m.json = "[1, 2]";
  e = expectError(m.write(tmp.path()));
  EXPECT_NE(std::string(e.what()).find("JSON object"), std::string::npos);
  m = MiniRecording();
  m.motion = "pelvis_ACCEL_x\tpelvis_ACCEL_z\n1\t2\n";
  e = expectError(m.write(tmp.path()));
  EXPECT_EQ(e.line(), 1u);
  EXPECT_EQ(e.column(), 2u);
  EXPECT_NE(std::string(e.what()).find("'pelvis_ACCEL_y'"), std::string::npos) << e.what();
}

TEST(MotionBIDSErrors, MixedQuaternionAndEulerComponents)
{
  TempDir tmp;
  MiniRecording m;
  m.channels = "name\tcomponent\ttype\ttracked_point\tunits\n"
               "q_w\tquat_w\tORNT\tpelvis\tn/a\n"
               "e_x\tx\tORNT\tpelvis\tdeg\n";
  const auto e = expectError(m.write(tmp.path()));
  EXPECT_EQ(e.line(), 3u);
  EXPECT_EQ(e.column(), 2u);
}

TEST(MotionBIDSErrors, NoTimeBase)
{
  TempDir tmp;
  MiniRecording m;
  m.channels = "name\tcomponent\ttype\ttracked_point\tunits\n"
               "pelvis_ACCEL_x\tx\tACCEL\tpelvis\tm/s^2\n"
               "pelvis_ACCEL_y\ty\tACCEL\tpelvis\tm/s^2\n";
  m.json = "{\"TaskName\": \"t\", \"SamplingFrequency\": \"n/a\"}";
  auto e = expectError(m.write(tmp.path()));
  EXPECT_NE(std::string(e.what()).find("no LATENCY channel"), std::string::npos);
  // A LATENCY time column with a gap.
  m.channels = "name\tcomponent\ttype\ttracked_point\tunits\n"
               "t\tn/a\tLATENCY\tn/a\ts\n"
               "pelvis_ACCEL_y\ty\tACCEL\tpelvis\tm/s^2\n";
  m.motion = "0\t1\nn/a\t2\n";
  e = expectError(m.write(tmp.path()));
  EXPECT_EQ(e.line(), 2u);
  EXPECT_EQ(e.column(), 1u);
}

// ---------------------------------------------------------------------------
// Robustness: arbitrary bytes give an Error or a table, never anything else.

TEST(MotionBIDSErrors, RandomAndTruncatedInputs)
{
  TempDir tmp;
  const std::string channels = slurp(kImuChannels);
  const std::string motion = slurp(kImuMotion);
  const std::string json = "{\"TaskName\": \"walk\", \"SamplingFrequency\": 100}";
  std::mt19937 rng(1234);
  int errors = 0, successes = 0;
  for (int iter = 0; iter < 600; ++iter)
  {
    std::string files[3] = { channels, motion, json };
    std::string& victim = files[iter % 3];
    switch ((iter / 3) % 4)
    {
      case 0: // truncate
        victim.resize(rng() % (victim.size() + 1));
        break;
      case 1: // flip bytes
        for (int k = 0; k < 1 + static_cast<int>(rng() % 8) && !victim.empty(); ++k)
        {
          victim[rng() % victim.size()] = static_cast<char>(rng() & 0xFF);
        }
        break;
      case 2: // insert structural characters
        for (int k = 0; k < 1 + static_cast<int>(rng() % 4); ++k)
        {
          const char pick[] = { '\t', '\n', '\r', '"', '{', '[', '\0', '-', 'e', '.' };
          victim.insert(victim.begin() + (rng() % (victim.size() + 1)), pick[rng() % sizeof(pick)]);
        }
        break;
      default: // pure random bytes
        victim.assign(rng() % 300, '\0');
        for (char& c : victim)
        {
          c = static_cast<char>(rng() & 0xFF);
        }
        break;
    }
    const std::string stem = (tmp.path() / "sub-01_task-walk_tracksys-imu_").string();
    spit(stem + "channels.tsv", files[0]);
    spit(stem + "motion.tsv", files[1]);
    spit(stem + "motion.json", files[2]);
    try
    {
      const imu::SignalTable t = imu::bids::read(stem + "motion.tsv");
      for (const auto& s : t.signals)
      {
        ASSERT_EQ(s.values.size(), t.rows() * s.componentNames.size());
      }
      ++successes;
    }
    catch (const imu::bids::Error& e)
    {
      ASSERT_FALSE(e.file().empty());
      ++errors;
    }
    catch (const std::exception& e)
    {
      FAIL() << "iteration " << iter << ": unexpected exception " << e.what();
    }
  }
  EXPECT_GT(errors, 100);
  EXPECT_GT(successes, 10);
}

// ---------------------------------------------------------------------------
// Writing and the round trip

namespace
{

/// Doubles spread over the whole range, with the awkward ones included.
double awkwardValue(std::mt19937_64& rng, std::size_t k)
{
  static const double specials[] = { 0.0, -0.0, 0.1, 1.0 / 3.0, 5e-324, 2.2250738585072014e-308,
    1.7976931348623157e308, -9.80665, 123456789.123456789, 1e-300 };
  if (k % 7 == 0)
  {
    return specials[(k / 7) % (sizeof(specials) / sizeof(double))];
  }
  std::uint64_t bits = rng();
  double v;
  std::memcpy(&v, &bits, sizeof(v));
  if (!std::isfinite(v))
  {
    v = static_cast<double>(bits % 100000) / 7.0;
  }
  return v;
}

imu::SignalTable makeTable(std::size_t rows)
{
  std::mt19937_64 rng(7);
  imu::SignalTable t;
  t.samplingFrequency = 60.0;
  for (std::size_t i = 0; i < rows; ++i)
  {
    t.time.push_back(static_cast<double>(i) / 60.0 + (i % 3 == 0 ? 1e-7 : 0.0)); // jittered
  }
  auto& acc = t.addSignal("upper_arm_left", "ACCEL", "m/s^2", { "x", "y", "z" });
  auto& gyr = t.addSignal("upper_arm_left", "GYRO", "rad/s", { "x", "y", "z" });
  auto& q = t.addSignal("upper_arm_left", "ORNT", "n/a", { "w", "x", "y", "z" });
  auto& knee = t.addSignal("knee_left", "JNTANG", "deg", { "" });
  auto& mag = t.addSignal("upper_arm_left", "MAGN", "a.u.", { "x", "y", "z" });
  std::size_t k = 0;
  for (imu::Signal* s : { &acc, &gyr, &q, &knee, &mag })
  {
    for (double& v : s->values)
    {
      v = awkwardValue(rng, k++);
    }
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // NaN cells only inside the table (short tables are made too; AddressSanitizer
  // caught row 4 of a 3-row table)
  long long accMissing = 0, qMissing = 0;
  for (std::size_t row : { std::size_t(1), std::size_t(4) })
  {
    if (row < rows)
    {
      acc.at(row, 2) = nan;
      ++accMissing;
    }
  }
  if (rows > 3)
  {
    q.at(3, 0) = nan;
    ++qMissing;
  }
  knee.at(0, 0) = nan;
  t.missingPerChannel = { { "knee_left_JNTANG", 1 } };
  if (accMissing)
  {
    t.missingPerChannel["upper_arm_left_ACCEL_z"] = accMissing;
  }
  if (qMissing)
  {
    t.missingPerChannel["upper_arm_left_ORNT_quat_w"] = qMissing;
  }
  t.metadata = { { "Manufacturer", "Xsens" }, { "ManufacturersModelName", "MTw Awinda" },
    { "TrackingSystemName", "Xsens MVN" }, { "DeviceSerialNumber", "00B4\t\"quoted\"" },
    { "SourceFile", "/somewhere/else.tsv" } };
  return t;
}

void expectBitIdentical(const imu::SignalTable& a, const imu::SignalTable& b)
{
  ASSERT_EQ(a.rows(), b.rows());
  for (std::size_t i = 0; i < a.rows(); ++i)
  {
    ASSERT_TRUE(sameBits(a.time[i], b.time[i])) << "time row " << i;
  }
  ASSERT_EQ(a.signals.size(), b.signals.size());
  for (const auto& s : a.signals)
  {
    const imu::Signal* r = b.find(s.name());
    ASSERT_NE(r, nullptr) << s.name();
    EXPECT_EQ(r->unit, s.unit) << s.name();
    EXPECT_EQ(r->componentNames, s.componentNames) << s.name();
    ASSERT_EQ(r->values.size(), s.values.size()) << s.name();
    for (std::size_t k = 0; k < s.values.size(); ++k)
    {
      if (std::isnan(s.values[k]))
      {
        EXPECT_TRUE(std::isnan(r->values[k])) << s.name() << "[" << k << "]";
      }
      else
      {
        EXPECT_TRUE(sameBits(s.values[k], r->values[k]))
          << s.name() << "[" << k << "]: " << s.values[k] << " vs " << r->values[k];
      }
    }
  }
  EXPECT_EQ(a.missingPerChannel, b.missingPerChannel);
}

} // namespace

TEST(MotionBIDSWrite, RoundTripIsBitIdentical)
{
  TempDir tmp;
  const imu::SignalTable t = makeTable(40);
  const fs::path motion = tmp.path() / "ds" / "sub-07" / "ses-2" / "motion" /
    "sub-07_ses-2_task-reach_run-1_tracksys-imu_motion.tsv";
  imu::bids::write(motion.string(), t);

  const imu::SignalTable r = imu::bids::read(motion.string());
  expectBitIdentical(t, r);
  EXPECT_EQ(r.samplingFrequency, 60.0);
  for (const auto& kv : t.metadata)
  {
    if (kv.first != "SourceFile")
    {
      EXPECT_EQ(r.metadata.at(kv.first), kv.second) << kv.first;
    }
  }
  EXPECT_EQ(r.metadata.at("SourceFile"), motion.string());
  EXPECT_EQ(r.metadata.at("TaskName"), "reach"); // from the task entity

  // The files themselves: no header row, a LATENCY channel first, BIDS fields.
  const std::string tsv = slurp(motion.string());
  EXPECT_EQ(tsv.substr(0, tsv.find('\t')), "1e-07"); // time[0] = 1e-7, shortest form
  const std::string channels = slurp(
    (motion.parent_path() / "sub-07_ses-2_task-reach_run-1_tracksys-imu_channels.tsv").string());
  EXPECT_EQ(channels.substr(0, channels.find('\n')),
    "name\tcomponent\ttype\ttracked_point\tunits\tsampling_frequency");
  EXPECT_NE(channels.find("\nlatency\tn/a\tLATENCY\tn/a\ts\t60\n"), std::string::npos);
  EXPECT_NE(channels.find("\nupper_arm_left_ORNT_quat_w\tquat_w\tORNT\tupper_arm_left\tn/a\t60\n"),
    std::string::npos);
  EXPECT_NE(
    channels.find("\nknee_left_JNTANG\tn/a\tJNTANG\tknee_left\tdeg\t60\n"), std::string::npos);
  const auto j = nlohmann::json::parse(slurp(
    (motion.parent_path() / "sub-07_ses-2_task-reach_run-1_tracksys-imu_motion.json").string()));
  EXPECT_EQ(j.at("TaskName"), "reach");
  EXPECT_EQ(j.at("SamplingFrequency"), 60.0);
  EXPECT_EQ(j.at("TrackingSystemName"), "Xsens MVN");
  EXPECT_EQ(j.at("Manufacturer"), "Xsens");
  EXPECT_EQ(j.at("MotionChannelCount"), 1 + 3 + 3 + 4 + 1 + 3);
  EXPECT_EQ(j.at("ACCELChannelCount"), 3);
  EXPECT_EQ(j.at("TrackedPointsCount"), 2);
  EXPECT_DOUBLE_EQ(j.at("RecordingDuration").get<double>(), 2.0 / 3.0); // 40 samples at 60 Hz
  EXPECT_FALSE(j.contains("SourceFile"));
  const auto dd =
    nlohmann::json::parse(slurp((tmp.path() / "ds" / "dataset_description.json").string()));
  EXPECT_EQ(dd.at("BIDSVersion"), "1.9.0");
  EXPECT_EQ(dd.at("DatasetType"), "raw");
  EXPECT_TRUE(dd.at("Name").is_string());
}

TEST(MotionBIDSWrite, SeveralTrackingSystemsAndIrregularSampling)
{
  TempDir tmp;
  const fs::path dir = tmp.path() / "sub-01" / "motion";
  imu::SignalTable imuTable = makeTable(5);
  imu::SignalTable optical;
  optical.time = { 0.0, 0.0085, 0.01675 };
  optical.samplingFrequency = std::numeric_limits<double>::quiet_NaN();
  auto& pos = optical.addSignal("heel_left", "POS", "m", { "x", "y", "z" });
  pos.values = { 1.0, -0.2505, 0.012, 1.0015, -0.25, 0.01225, 1.003, -0.249, 0.0125 };
  optical.metadata["Manufacturer"] = "Vicon";
  imu::bids::write((dir / "sub-01_task-walk_tracksys-imu_motion.tsv").string(), imuTable);
  imu::bids::write((dir / "sub-01_task-walk_tracksys-optical_motion.tsv").string(), optical);

  const imu::SignalTable a =
    imu::bids::read((dir / "sub-01_task-walk_tracksys-imu_motion.tsv").string());
  const imu::SignalTable b =
    imu::bids::read((dir / "sub-01_task-walk_tracksys-optical_motion.tsv").string());
  expectBitIdentical(imuTable, a);
  expectBitIdentical(optical, b);
  EXPECT_TRUE(std::isnan(b.samplingFrequency));
  EXPECT_EQ(b.metadata.at("TrackingSystemName"), "optical"); // the label, no metadata
  EXPECT_EQ(b.metadata.at("Manufacturer"), "Vicon");
  EXPECT_EQ(b.metadata.at("RecordingDuration"), "0.01675"); // irregular: the time span
  EXPECT_TRUE(fs::exists(tmp.path() / "dataset_description.json"));
}

TEST(MotionBIDSWrite, RejectsBadPathsAndTables)
{
  TempDir tmp;
  const imu::SignalTable t = makeTable(3);
  auto expectWriteError = [&](const std::string& path, const imu::SignalTable& table)
  {
    try
    {
      imu::bids::write(path, table);
      ADD_FAILURE() << "no error for " << path;
    }
    catch (const imu::bids::Error& e)
    {
      EXPECT_FALSE(e.file().empty());
    }
  };
  expectWriteError((tmp.path() / "sub-01_task-a_tracksys-imu_data.tsv").string(), t);
  expectWriteError((tmp.path() / "sub-01_task-a_motion.tsv").string(), t);
  expectWriteError((tmp.path() / "sub-01_tracksys-imu_motion.tsv").string(), t);
  expectWriteError((tmp.path() / "recording.csv").string(), t);
  imu::SignalTable badUnit = t;
  badUnit.signals[0].unit = "furlong";
  expectWriteError((tmp.path() / "sub-01_task-a_tracksys-imu_motion.tsv").string(), badUnit);
  imu::SignalTable badSize = t;
  badSize.signals[1].values.pop_back();
  expectWriteError((tmp.path() / "sub-01_task-a_tracksys-imu_motion.tsv").string(), badSize);
  // The parent is a file, so the folder cannot be created.
  spit(tmp.path() / "blocker", "x");
  expectWriteError((tmp.path() / "blocker" / "sub-01_task-a_tracksys-imu_motion.tsv").string(), t);
}

TEST(MotionBIDSWrite, FormatNumberIsShortestRoundTrip)
{
  EXPECT_EQ(imu::bids::formatNumber(0.1), "0.1");
  EXPECT_EQ(imu::bids::formatNumber(100.0), "100");
  EXPECT_EQ(imu::bids::formatNumber(-0.0), "-0");
  EXPECT_EQ(imu::bids::formatNumber(1e-7), "1e-07");
  EXPECT_EQ(imu::bids::formatNumber(std::numeric_limits<double>::quiet_NaN()), "n/a");
}

// Rounded writing (SignificantDigits): values read back equal to the same number
// rounded by printf's %.*g (an independent formatter), the time column stays exact.
TEST(MotionBIDSWrite, SignificantDigitsRoundsValuesButNotTime)
{
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "imu_bids_digits_test";
  fs::remove_all(dir);
  imu::SignalTable t;
  t.samplingFrequency = 60.0;
  t.time = { 0.0, 1.0 / 60.0, 2.0 / 60.0 };
  auto& s = t.addSignal("pelvis", "GYRO", "rad/s", imu::contractComponents("GYRO", 3));
  s.values = { 0.1234567891234, -12.3456789123, 1e-9 / 3.0, 10.799999999999999, 0.0, -0.0,
    std::nan(""), 123456789.123, 2.0 / 3.0 };
  imu::bids::WriteOptions options;
  options.significantDigits = 7;
  const std::string path = (dir / "sub-01_task-x_tracksys-imu_motion.tsv").string();
  imu::bids::write(path, t, options);
  const imu::SignalTable back = imu::bids::read(path);
  ASSERT_EQ(back.time, t.time);
  const imu::Signal* g = back.find("pelvis_GYRO");
  ASSERT_NE(g, nullptr);
  for (std::size_t i = 0; i < s.values.size(); ++i)
  {
    if (std::isnan(s.values[i]))
    {
      EXPECT_TRUE(std::isnan(g->values[i]));
      continue;
    }
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%.7g", s.values[i]);
    EXPECT_EQ(g->values[i], std::strtod(buf, nullptr)) << "value " << i;
  }
  fs::remove_all(dir);
}

// ---------------------------------------------------------------------------
// Hostile input (issue 11): each case as it was found, with the clear error
// that replaces the crash, hang, huge allocation or silently wrong table.

namespace
{
/// Reads on another thread; fails the test instead of hanging.
std::string errorWithin(const std::string& path, int seconds = 10)
{
  auto f = std::async(std::launch::async,
    [path]
    {
      try
      {
        imu::bids::read(path);
      }
      catch (const imu::bids::Error& e)
      {
        return std::string(e.what());
      }
      return std::string("(read without error)");
    });
  if (f.wait_for(std::chrono::seconds(seconds)) != std::future_status::ready)
  {
    ADD_FAILURE() << "reading " << path << " hung";
    std::_Exit(1); // the reader thread cannot be cancelled
  }
  return f.get();
}

std::string withSamplingFrequency(const std::string& value)
{
  return "{\n  \"TaskName\": \"t\",\n  \"SamplingFrequency\": " + value + "\n}\n";
}
} // namespace

TEST(MotionBIDSHostile, DeeplyNestedSidecarValueIsAnErrorNotAStackOverflow)
{
  // 80,000 levels of nesting in a 160 KB file, in the recording's own sidecar
  // and inherited from the dataset root (where it used to break every recording).
  TempDir tmp;
  const std::string deep = std::string(80000, '[') + "50" + std::string(80000, ']');
  MiniRecording m;
  m.json = withSamplingFrequency(deep);
  const fs::path dir = tmp.path() / "sub-01" / "motion";
  const std::string motion = m.write(dir);
  auto e = expectError(motion);
  EXPECT_EQ(e.line(), 3u);
  EXPECT_NE(e.message().find("nested deeper than 64 levels"), std::string::npos) << e.what();

  m.json = withSamplingFrequency("50");
  m.write(dir);
  spit(tmp.path() / "dataset_description.json", "{\"Name\": \"x\", \"BIDSVersion\": \"1.9.0\"}");
  spit(tmp.path() / "task-t_tracksys-imu_motion.json", "{\"Manufacturer\": " + deep + "}");
  e = expectError(motion);
  EXPECT_EQ(fs::path(e.file()).filename(), "task-t_tracksys-imu_motion.json") << e.what();
  EXPECT_NE(e.message().find("nested deeper"), std::string::npos) << e.what();
}

TEST(MotionBIDSHostile, DuplicateKeysAndOutOfRangeNumbersInTheSidecar)
{
  TempDir tmp;
  MiniRecording m;
  m.json =
    "{\n  \"SamplingFrequency\": 0,\n  \"TaskName\": \"t\",\n  \"SamplingFrequency\": 250\n}\n";
  auto e = expectError(m.write(tmp.path()));
  EXPECT_EQ(e.line(), 4u);
  EXPECT_EQ(e.column(), 3u);
  EXPECT_NE(e.message().find("appears twice"), std::string::npos) << e.what();
  m.json = withSamplingFrequency("1e400");
  e = expectError(m.write(tmp.path()));
  EXPECT_EQ(e.line(), 3u);
  EXPECT_NE(e.message().find("out of the range of a double"), std::string::npos) << e.what();
}

TEST(MotionBIDSHostile, SamplingFrequencyOutsidePlausibleRatesIsAnError)
{
  TempDir tmp;
  for (const char* bad : { "5e-324", "1e-320", "1e-300", "0", "-50", "1e300", "2e6" })
  {
    MiniRecording m;
    m.channels = "name\tcomponent\ttype\ttracked_point\tunits\n"
                 "pelvis_ACCEL_x\tx\tACCEL\tpelvis\tm/s^2\n"
                 "pelvis_ACCEL_y\ty\tACCEL\tpelvis\tm/s^2\n";
    m.json = withSamplingFrequency(bad);
    const auto e = expectError(m.write(tmp.path()));
    EXPECT_EQ(e.line(), 3u) << bad;
    EXPECT_EQ(e.column(), 3u) << bad;
    EXPECT_NE(e.message().find("in [0.001, 1e+06]"), std::string::npos) << e.what();
  }
  MiniRecording m;
  m.channels = "name\tcomponent\ttype\ttracked_point\tunits\tsampling_frequency\n"
               "pelvis_ACCEL_x\tx\tACCEL\tpelvis\tm/s^2\t5e-324\n"
               "pelvis_ACCEL_y\ty\tACCEL\tpelvis\tm/s^2\t5e-324\n";
  m.json = "{\"TaskName\": \"t\"}";
  const auto e = expectError(m.write(tmp.path()));
  EXPECT_EQ(e.line(), 2u);
  EXPECT_EQ(e.column(), 6u);
}

TEST(MotionBIDSHostile, SampleTimesMustBeFiniteAndIncrease)
{
  TempDir tmp;
  MiniRecording m;
  m.channels = "name\tcomponent\ttype\ttracked_point\tunits\n"
               "t\tn/a\tLATENCY\tn/a\ts\n"
               "pelvis_ACCEL_x\tx\tACCEL\tpelvis\tm/s^2\n";
  m.json = "{\"TaskName\": \"t\", \"SamplingFrequency\": \"n/a\"}";
  const struct
  {
    const char* motion;
    std::size_t line;
    const char* says;
  } cases[] = {
    { "0\t1\n0.02\t2\n0.01\t3\n", 3, "goes back to" },
    { "0\t1\n0.02\t2\n0.02\t3\n", 3, "repeats" },
    { "0\t1\ninf\t2\n", 2, "non-finite" },
    { "-inf\t1\n0\t2\n", 1, "non-finite" },
  };
  for (const auto& c : cases)
  {
    m.motion = c.motion;
    const auto e = expectError(m.write(tmp.path()));
    EXPECT_EQ(e.line(), c.line) << c.motion;
    EXPECT_EQ(e.column(), 1u) << c.motion;
    EXPECT_NE(e.message().find(c.says), std::string::npos) << e.what();
  }
  // A LATENCY in ms overflowing nothing, an increasing one, reads.
  m.motion = "0\t1\n1e-9\t2\n";
  EXPECT_EQ(imu::bids::read(m.write(tmp.path())).rows(), 2u);
}

TEST(MotionBIDSHostile, NonFiniteCellsAndOverflowingConversionsAreErrors)
{
  TempDir tmp;
  for (const char* cell : { "inf", "-inf", "nan", "NaN", "infinity" })
  {
    MiniRecording m;
    m.motion = std::string("1\t2\n3\t") + cell + "\n5\t6\n";
    const auto e = expectError(m.write(tmp.path()));
    EXPECT_EQ(e.line(), 2u) << cell;
    EXPECT_EQ(e.column(), 2u) << cell;
    EXPECT_NE(e.message().find("non-finite value"), std::string::npos) << e.what();
  }
  MiniRecording m;
  m.channels = "name\tcomponent\ttype\ttracked_point\tunits\n"
               "pelvis_ACCEL_x\tx\tACCEL\tpelvis\tg\n"
               "pelvis_ACCEL_y\ty\tACCEL\tpelvis\tg\n";
  m.motion = "1\t2\n3\t1e308\n";
  const auto e = expectError(m.write(tmp.path()));
  EXPECT_EQ(e.line(), 2u);
  EXPECT_EQ(e.column(), 2u);
  EXPECT_NE(e.message().find("out of range in m/s^2"), std::string::npos) << e.what();
}

TEST(MotionBIDSHostile, NamesThatWouldCollideOrBeCutShortAreErrors)
{
  TempDir tmp;
  MiniRecording m;
  // A channel of type "time" without a point would have replaced the time column.
  m.channels = "name\tcomponent\ttype\ttracked_point\tunits\tsampling_frequency\n"
               "pelvis_ACCEL_x\tx\tACCEL\tpelvis\tm/s^2\t50\n"
               "time\tn/a\ttime\tn/a\ts\t50\n";
  auto e = expectError(m.write(tmp.path()));
  EXPECT_EQ(e.line(), 3u);
  EXPECT_EQ(e.column(), 3u);
  EXPECT_NE(e.message().find("not a Motion-BIDS type"), std::string::npos) << e.what();
  // A no-point type "a_ACCEL" would have met point a's ACCEL in one array name.
  m.channels = "name\tcomponent\ttype\ttracked_point\tunits\tsampling_frequency\n"
               "a_ACCEL_x\tx\tACCEL\ta\tm/s^2\t50\n"
               "b\tn/a\ta_ACCEL\tn/a\tm/s^2\t50\n";
  e = expectError(m.write(tmp.path()));
  EXPECT_EQ(e.line(), 3u);
  EXPECT_NE(e.message().find("not a Motion-BIDS type"), std::string::npos) << e.what();
  // Points differing only after a NUL byte would have become one VTK array.
  m.channels = std::string("name\tcomponent\ttype\ttracked_point\tunits\tsampling_frequency\n"
                           "a1\tx\tACCEL\ta") +
    '\0' + "1\tm/s^2\t50\n" + "a2\tx\tACCEL\ta" + '\0' + "2\tm/s^2\t50\n";
  e = expectError(m.write(tmp.path()));
  EXPECT_EQ(e.line(), 2u);
  EXPECT_EQ(e.column(), 4u);
  EXPECT_NE(e.message().find("control character"), std::string::npos) << e.what();
}

TEST(MotionBIDSHostile, SpecialFilesAreRefusedBeforeAnyRead)
{
  TempDir tmp;
  const fs::path dir = tmp.path() / "sub-01" / "motion";
  const std::string motion = MiniRecording().write(dir);
  // A FIFO as motion.tsv: opening it for reading would wait for a writer forever.
  fs::remove(motion);
  ASSERT_EQ(::mkfifo(motion.c_str(), 0600), 0);
  std::string what = errorWithin(motion);
  EXPECT_NE(what.find("is a FIFO (named pipe), not a file"), std::string::npos) << what;
  fs::remove(motion);
  MiniRecording().write(dir);
  // A sibling channels.tsv that is a FIFO or a folder: an error naming it, not
  // silently replaced by an inherited channels.tsv.
  spit(tmp.path() / "dataset_description.json", "{\"Name\": \"x\", \"BIDSVersion\": \"1.9.0\"}");
  spit(tmp.path() / "task-t_tracksys-imu_channels.tsv", MiniRecording().channels);
  const fs::path channels = dir / "sub-01_task-t_tracksys-imu_channels.tsv";
  fs::remove(channels);
  ASSERT_EQ(::mkfifo(channels.c_str(), 0600), 0);
  what = errorWithin(motion);
  EXPECT_NE(what.find("sub-01_task-t_tracksys-imu_channels.tsv: is a FIFO"), std::string::npos)
    << what;
  fs::remove(channels);
  fs::create_directory(channels);
  what = errorWithin(motion);
  EXPECT_NE(what.find("is a directory, not a file"), std::string::npos) << what;
  fs::remove(channels);
  // The sidecar as a link to /dev/zero (which never ends).
  const fs::path json = dir / "sub-01_task-t_tracksys-imu_motion.json";
  fs::remove(json);
  fs::create_symlink("/dev/zero", json);
  what = errorWithin(motion);
  EXPECT_NE(what.find("is a character device"), std::string::npos) << what;
}

TEST(MotionBIDSHostile, NoUnrelatedAncestorIsTakenForTheDatasetRoot)
{
  // A recording whose dataset has no dataset_description.json, inside a
  // folder tree that has one further up (another dataset, a home folder).
  TempDir tmp;
  spit(
    tmp.path() / "dataset_description.json", "{\"Name\": \"other\", \"BIDSVersion\": \"1.9.0\"}");
  spit(
    tmp.path() / "task-t_tracksys-imu_motion.json", "{\"Manufacturer\": \"from another dataset\"}");
  spit(tmp.path() / "task-t_tracksys-imu_channels.tsv", MiniRecording().channels);
  const fs::path dir = tmp.path() / "projects" / "study" / "sub-01" / "motion";
  MiniRecording m;
  const std::string motion = m.write(dir);
  imu::SignalTable t = imu::bids::read(motion);
  EXPECT_EQ(t.metadata.count("Manufacturer"), 0u) << "inherited from an unrelated folder";
  // Its own root, once it has a description, is inherited from.
  spit(tmp.path() / "projects" / "study" / "dataset_description.json",
    "{\"Name\": \"s\", \"BIDSVersion\": \"1.9.0\"}");
  spit(tmp.path() / "projects" / "study" / "task-t_tracksys-imu_motion.json",
    "{\"Manufacturer\": \"ours\"}");
  t = imu::bids::read(motion);
  EXPECT_EQ(t.metadata.at("Manufacturer"), "ours");
}

TEST(MotionBIDSHostile, ChannelsHeaderWithMillionsOfColumnsIsRefusedAtOnce)
{
  TempDir tmp;
  MiniRecording m;
  std::string header = "name\tcomponent\ttype\ttracked_point\tunits";
  for (int i = 0; i < 5000000; ++i)
  {
    header += "\tx";
  }
  m.channels = header + "\n" + "a\tx\tACCEL\ta\tm/s^2" + std::string(5000000, '\t') + "\n";
  const auto e = expectError(m.write(tmp.path()));
  EXPECT_EQ(e.line(), 1u);
  EXPECT_NE(e.message().find("5000005 columns"), std::string::npos) << e.what();
}

namespace
{
std::string writeError(const std::string& path, const imu::SignalTable& t)
{
  try
  {
    imu::bids::write(path, t);
  }
  catch (const imu::bids::Error& e)
  {
    return e.what();
  }
  return "(written)";
}
} // namespace

TEST(MotionBIDSHostile, TheWriterRefusesWhatWouldNotReadBackAndWritesNothing)
{
  TempDir tmp;
  const fs::path dir = tmp.path() / "sub-01" / "motion";
  const std::string path = (dir / "sub-01_task-t_tracksys-imu_motion.tsv").string();
  auto bad = [&](const std::function<void(imu::SignalTable&)>& spoil, const char* says)
  {
    imu::SignalTable t = makeTable(5);
    spoil(t);
    const std::string what = writeError(path, t);
    EXPECT_NE(what.find(says), std::string::npos) << what;
    EXPECT_FALSE(fs::exists(dir)) << "files written before the error: " << what;
  };
  bad([](imu::SignalTable& t) { t.metadata["Operator"] = "J\xfcrgen"; }, "is not UTF-8 text");
  bad([](imu::SignalTable& t) { t.signals[0].point = "left\tknee"; }, "holds a control character");
  bad([](imu::SignalTable& t) { t.signals[0].point = "knee\n"; }, "holds a control character");
  bad([](imu::SignalTable& t) { t.signals[0].point = "knee "; }, "ends with a space");
  bad([](imu::SignalTable& t) { t.time[2] = std::numeric_limits<double>::quiet_NaN(); },
    "must be finite and increase");
  bad([](imu::SignalTable& t) { t.time[3] = std::numeric_limits<double>::infinity(); },
    "must be finite and increase");
  bad([](imu::SignalTable& t) { t.time[3] = t.time[2]; }, "must be finite and increase");
  bad([](imu::SignalTable& t)
    { t.signals[0].values[4] = -std::numeric_limits<double>::infinity(); },
    "is infinite");
}

TEST(MotionBIDSHostile, AFailedExportLeavesThePreviousDatasetIntact)
{
  TempDir tmp;
  const fs::path dir = tmp.path() / "sub-01" / "motion";
  const std::string path = (dir / "sub-01_task-t_tracksys-imu_motion.tsv").string();
  const imu::SignalTable small = makeTable(5);
  imu::bids::write(path, small);
  std::map<std::string, std::string> before;
  for (const auto& f : fs::recursive_directory_iterator(tmp.path()))
  {
    if (f.is_regular_file())
    {
      before[f.path().string()] = slurp(f.path().string());
    }
  }
  // A larger export in a child whose file-size limit (RLIMIT_FSIZE, standing
  // in for a full disk) stops it mid-way.
  const std::string what =
    imu_test::inChildWithFileSizeLimit(20000, [&] { return writeError(path, makeTable(5000)); });
  EXPECT_NE(what.find("write error: File too large"), std::string::npos)
    << what; // the system's reason
  std::map<std::string, std::string> after;
  for (const auto& f : fs::recursive_directory_iterator(tmp.path()))
  {
    if (f.is_regular_file())
    {
      after[f.path().string()] = slurp(f.path().string());
    }
  }
  EXPECT_EQ(after, before) << "the failed export changed or left files";
  expectBitIdentical(small, imu::bids::read(path));
}

TEST(MotionBIDSHostile, SymbolicLinksInTheRecordingFolderAreNotFollowed)
{
  TempDir tmp;
  const fs::path outside = tmp.path() / "outside";
  fs::create_directories(outside);
  fs::create_directories(tmp.path() / "ds" / "sub-01");
  fs::create_directory_symlink(outside, tmp.path() / "ds" / "sub-01" / "motion");
  const std::string path =
    (tmp.path() / "ds" / "sub-01" / "motion" / "sub-01_task-t_tracksys-imu_motion.tsv").string();
  const std::string what = writeError(path, makeTable(5));
  EXPECT_NE(what.find("is a symbolic link"), std::string::npos) << what;
  EXPECT_TRUE(fs::is_empty(outside));
  // A planted link in place of a file is not written through either.
  fs::remove(tmp.path() / "ds" / "sub-01" / "motion");
  fs::create_directories(tmp.path() / "ds" / "sub-01" / "motion");
  fs::create_symlink(outside / "victim.json",
    tmp.path() / "ds" / "sub-01" / "motion" / "sub-01_task-t_tracksys-imu_motion.json");
  const std::string what2 = writeError(path, makeTable(5));
  EXPECT_NE(what2.find("is a symbolic link; refusing to write through it"), std::string::npos)
    << what2;
  EXPECT_TRUE(fs::is_empty(outside));
}

TEST(MotionBIDSHostile, AnExportedLiveWindowIsARecordingWhenReadBack)
{
  // A window of the live source written as it is: its live-window fields do
  // not go into the sidecar, and a sidecar that has them is not taken for a
  // live window either (every stage would have treated the file as a stream).
  TempDir tmp;
  imu::SignalTable t = makeTable(5);
  t.metadata["LiveStream"] = "1";
  t.metadata["LiveSessionId"] = "20261216T000000Z-0001";
  t.metadata["LiveFirstSample"] = "120";
  t.metadata["LiveSessionSamples"] = "125";
  t.metadata["LiveEvents"] = "Info: started\n";
  const std::string path =
    (tmp.path() / "sub-01" / "motion" / "sub-01_task-t_tracksys-imu_motion.tsv").string();
  imu::bids::write(path, t);
  const auto j = nlohmann::json::parse(
    slurp((tmp.path() / "sub-01" / "motion" / "sub-01_task-t_tracksys-imu_motion.json").string()));
  EXPECT_FALSE(j.contains("LiveStream"));
  EXPECT_FALSE(j.contains("LiveFirstSample"));
  EXPECT_FALSE(j.contains("LiveEvents"));
  EXPECT_FALSE(j.contains("LiveSessionId")); // not a BIDS key: the project's file has it
  const auto extras = nlohmann::json::parse(slurp(
    (tmp.path() / "sub-01" / "motion" / "sub-01_task-t_tracksys-imu_imumocap.json").string()));
  EXPECT_EQ(extras.at("LiveSessionId"), "20261216T000000Z-0001"); // provenance stays
  EXPECT_FALSE(extras.contains("LiveStream"));
  MiniRecording m;
  m.json = "{\"TaskName\": \"t\", \"SamplingFrequency\": 50, \"LiveStream\": \"1\", "
           "\"LiveFirstSample\": \"0\"}";
  const imu::SignalTable r = imu::bids::read(m.write(tmp.path()));
  EXPECT_EQ(r.metadata.count("LiveStream"), 0u);
}

TEST(MotionBIDS, TheSidecarHoldsOnlyBidsKeysAndTheRestGoesBesideIt)
{
  // The BIDS validator's motion schema allows no other top-level keys, and wants numbers as
  // numbers: the writer keeps BIDS keys in _motion.json (typed), puts the project's
  // metadata, typed, in _imumocap.json, lists that in .bidsignore, and reads both back.
  TempDir tmp;
  imu::SignalTable t = makeTable(5);
  t.metadata["Manufacturer"] = "simulated";
  t.metadata["Duration"] = "47.05693039";
  t.metadata["MagneticDisturbance"] = "0 0 0";
  t.metadata["SensorModel"] = "gyro = omega + b(t) + n";
  t.metadata["RandomSeed"] = "2017";
  t.metadata["Ratio"] = "1.0"; // not a shortest form: stays text, so it reads back the same
  const fs::path dir = tmp.path() / "sub-01" / "motion";
  const std::string path = (dir / "sub-01_task-t_tracksys-imu_motion.tsv").string();
  imu::bids::write(path, t);
  const auto j =
    nlohmann::json::parse(slurp((dir / "sub-01_task-t_tracksys-imu_motion.json").string()));
  // the motion sidecar's keys in the BIDS validator 1.15 schema
  // (validators/json/schemas/motion.json)
  const std::set<std::string> bidsKeys = { "TaskName", "TaskDescription", "Instructions",
    "CogAtlasID", "CogPOID", "InstitutionName", "InstitutionAddress", "InstitutionalDepartmentName",
    "EpochLength", "RecordingType", "SubjectArtefactDescription", "MotionChannelCount",
    "TrackingSystemName", "DeviceSerialNumber", "SoftwareVersions", "Manufacturer",
    "ManufacturersModelName", "TrackedPointsCount", "RecordingDuration", "SamplingFrequency",
    "SamplingFrequencyEffective", "SoftwareFilters", "ACCELChannelCount", "ANGACCELChannelCount",
    "GYROChannelCount", "JNTANGChannelCount", "MAGNChannelCount", "MISCChannelCount",
    "ORNTChannelCount", "POSChannelCount", "VELChannelCount", "LATENCYChannelCount",
    "MissingValues" };
  for (auto it = j.begin(); it != j.end(); ++it)
  {
    EXPECT_TRUE(bidsKeys.count(it.key())) << "not a BIDS motion key: " << it.key();
  }
  EXPECT_TRUE(j.at("SamplingFrequency").is_number());
  EXPECT_TRUE(j.at("RecordingDuration").is_number());
  EXPECT_EQ(j.at("Manufacturer"), "simulated");
  const auto x =
    nlohmann::json::parse(slurp((dir / "sub-01_task-t_tracksys-imu_imumocap.json").string()));
  EXPECT_TRUE(x.at("Duration").is_number_float());
  EXPECT_DOUBLE_EQ(x.at("Duration").get<double>(), 47.05693039);
  ASSERT_TRUE(x.at("MagneticDisturbance").is_array());
  EXPECT_EQ(x.at("MagneticDisturbance").size(), 3u);
  EXPECT_TRUE(x.at("RandomSeed").is_number());
  EXPECT_TRUE(x.at("SensorModel").is_string());
  EXPECT_TRUE(x.at("Ratio").is_string());
  const std::string ignore = slurp((tmp.path() / ".bidsignore").string());
  EXPECT_NE(ignore.find("*_imumocap.json"), std::string::npos) << ignore;
  const auto dd = nlohmann::json::parse(slurp((tmp.path() / "dataset_description.json").string()));
  EXPECT_EQ(dd.at("DatasetType"), "raw");
  // read back: the same metadata text
  const imu::SignalTable r = imu::bids::read(path);
  for (const char* k :
    { "Manufacturer", "Duration", "MagneticDisturbance", "SensorModel", "RandomSeed", "Ratio" })
  {
    ASSERT_TRUE(r.metadata.count(k)) << k;
    EXPECT_EQ(r.metadata.at(k), t.metadata.at(k)) << k;
  }
  // a second recording in the same dataset does not list the pattern twice
  imu::bids::write((dir / "sub-01_task-u_tracksys-imu_motion.tsv").string(), t);
  const std::string again = slurp((tmp.path() / ".bidsignore").string());
  EXPECT_EQ(again.find("*_imumocap.json"), again.rfind("*_imumocap.json")) << again;
  // written over without project metadata: the project's file goes
  imu::SignalTable plain = makeTable(5);
  imu::bids::write(path, plain);
  EXPECT_FALSE(fs::exists(dir / "sub-01_task-t_tracksys-imu_imumocap.json"));
}

TEST(MotionBIDS, UnderDerivativesTheDatasetIsADerivative)
{
  TempDir tmp;
  const fs::path root = tmp.path() / "derivatives" / "imumocap";
  imu::bids::write(
    (root / "sub-01" / "motion" / "sub-01_task-t_tracksys-imu_motion.tsv").string(), makeTable(4));
  const auto dd = nlohmann::json::parse(slurp((root / "dataset_description.json").string()));
  EXPECT_EQ(dd.at("DatasetType"), "derivative");
  ASSERT_TRUE(dd.at("GeneratedBy").is_array());
  EXPECT_EQ(dd.at("GeneratedBy").at(0).at("Name"), "IMUMotionCapture");
}
