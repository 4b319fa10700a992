// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: the Motion-BIDS reader (imu/io/MotionBIDS.h) on whole
// recordings, TSV and JSON together. The input is a multi-part text
// (FuzzSupport.h), parts in this order:
//   0 motion.tsv   1 channels.tsv   2 motion.json (next to the data file)
//   3 motion.json at the dataset root (inherited; with a dataset_description.json)
//   4 channels.tsv at the dataset root (inherited)
//   5 the data file's name (entities), e.g. sub-01_task-walk_tracksys-imu_motion.tsv
// A missing part, or a part that is exactly "@absent", means no such file
// (parts 3 and 4 are absent unless given). Checks: BidsHarness.h.
// Mutations: tables edited as tables (TextMutators.h), sidecars as JSON
// trees (JsonMutator.h), the file name by entities, and across parts (a
// motion row as wide as channels.tsv lists channels, the channel names as a
// header row, a part removed or restored).
#include "BidsHarness.h"
#include "FuzzTarget.h"
#include "JsonMutator.h"
#include "TextMutators.h"

#include <string>
#include <vector>

namespace
{
using namespace imu::fuzz;

const std::string Absent = "@absent";

const TsvMutator& tsvMutator()
{
  static const TsvMutator m({ "name", "component", "type", "tracked_point", "units",
    "sampling_frequency", "description", "status", "ACCEL", "GYRO", "MAGN", "ORNT", "POS",
    "LATENCY", "VEL", "ANGACCEL", "JNTANG", "MISC", "x", "y", "z", "quat_w", "quat_x", "quat_y",
    "quat_z", "n/a", "m/s^2", "m/s2", "g", "deg/s", "rad/s", "dps", "uT", "nT", "mT", "G", "gauss",
    "a.u.", "m", "mm", "cm", "s", "ms", "deg", "rad", "\xC2\xB0/s", "\xC2\xB5T", "pelvis",
    "sternum", "hip", "head", "t", "latency" });
  return m;
}

const JsonMutator& jsonMutator()
{
  static const JsonMutator m(
    { "SamplingFrequency", "TaskName", "TrackingSystemName", "Manufacturer",
      "ManufacturersModelName", "RecordingDuration", "MotionChannelCount", "ACCELChannelCount",
      "SoftwareVersions", "Name", "BIDSVersion" },
    { "n/a", "walk", "imu", "Xsens", "fuzz" },
    { "{\"SamplingFrequency\": 100, \"TaskName\": \"walk\"}", "{\"SamplingFrequency\": \"n/a\"}" });
  return m;
}

std::vector<std::string> partsOf(const std::uint8_t* data, std::size_t size)
{
  std::vector<std::string> p = splitParts(data, size);
  p.resize(6, Absent);
  if (p[3].empty())
  {
    p[3] = Absent;
  }
  if (p[4].empty())
  {
    p[4] = Absent;
  }
  return p;
}

/// Names of the channels of a channels.tsv text (its first column after the header).
std::vector<std::string> channelNames(const std::string& channels)
{
  std::vector<std::string> names;
  const TsvTable t = parseTsv(channels);
  for (std::size_t r = 1; r < t.rows.size(); ++r)
  {
    if (!t.rows[r].empty())
    {
      names.push_back(t.rows[r][0]);
    }
  }
  return names;
}

std::string mutateName(const std::string& name, Rng& rng)
{
  static const std::vector<std::string> names = { "sub-01_task-walk_tracksys-imu_motion.tsv",
    "sub-01_ses-1_task-walk_tracksys-imu_motion.tsv",
    "sub-01_task-walk_acq-a_run-1_tracksys-imu_motion.tsv",
    "sub-01_task-walk_tracksys-imu_channels.tsv", "sub-01_task-walk_motion.tsv",
    "task-walk_tracksys-imu_motion.tsv", "sub-01_task-walk_tracksys-imu_motion.TSV",
    "sub-01_task-walk_tracksys-_motion.tsv", "sub-01__task-walk_tracksys-imu_motion.tsv",
    "sub-01_task-walk_tracksys-imu_tracksys-opt_motion.tsv",
    "sub-01_task-walk-x_tracksys-imu_motion.tsv", "_motion.tsv", "motion.tsv",
    "sub-01_task-walk_tracksys-imu_.tsv", "sub-01_task-walk_tracksys-imu_motion",
    "sub-01_task-walk_tracksys-imu_desc-x_motion.tsv" };
  if (rng.oneIn(2))
  {
    return rng.pick(names);
  }
  return mutateBytes(name.empty() || name == Absent ? names[0] : name, 160, rng);
}

} // namespace

std::size_t imuFuzzMutate(std::uint8_t* data, std::size_t size, std::size_t maxSize, unsigned seed)
{
  Rng rng(seed);
  if (rng.oneIn(8))
  {
    return emit(mutateBytes(std::string(reinterpret_cast<const char*>(data), size), maxSize, rng),
      data, maxSize);
  }
  std::vector<std::string> p = partsOf(data, size);
  const std::size_t budget = maxSize > size ? maxSize - size : 0;
  auto room = [&](const std::string& part) { return part.size() + budget; };
  switch (rng.below(12))
  {
    case 0:
    case 1:
    case 2:
      p[0] = tsvMutator().mutate(p[0], room(p[0]), rng);
      break;
    case 3:
    case 4:
      p[1] = tsvMutator().mutate(p[1], room(p[1]), rng);
      break;
    case 5:
    case 6:
      p[2] = jsonMutator().mutate(p[2] == Absent ? "{}" : p[2], room(p[2]), rng);
      break;
    case 7:
    {
      const std::size_t i = rng.oneIn(2) ? 3 : 4;
      if (p[i] == Absent)
      {
        p[i] = i == 3 ? "{\"SamplingFrequency\": 100}" : p[1];
      }
      else
      {
        p[i] = i == 3 ? jsonMutator().mutate(p[i], room(p[i]), rng)
                      : tsvMutator().mutate(p[i], room(p[i]), rng);
      }
      break;
    }
    case 8:
      p[5] = mutateName(p[5], rng);
      break;
    case 9: // a motion row as wide as the channel list
    {
      const std::size_t n = channelNames(p[1]).size();
      TsvTable t = parseTsv(p[0]);
      t.rows.insert(t.rows.begin() + static_cast<std::ptrdiff_t>(rng.below(t.rows.size() + 1)),
        tsvMutator().numericRow(n == 0 ? 1 : n, rng));
      p[0] = writeTsv(t);
      break;
    }
    case 10: // the channel names as a header row of motion.tsv
    {
      TsvTable t = parseTsv(p[0]);
      t.rows.insert(t.rows.begin(), channelNames(p[1]));
      p[0] = writeTsv(t);
      break;
    }
    default: // remove or restore a file
    {
      const std::size_t i = 1 + rng.below(4);
      p[i] = p[i] == Absent ? (i == 2 || i == 3 ? "{\"SamplingFrequency\": 100}" : p[1]) : Absent;
      break;
    }
  }
  const std::size_t n = emit(joinParts(p), data, maxSize);
  return n ? n
           : emit(mutateBytes(std::string(reinterpret_cast<const char*>(data), size), maxSize, rng),
               data, maxSize);
}

IMU_FUZZ_TARGET(64 * 1024, imu::fuzz::partsCrossOver)

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  const std::vector<std::string> p = partsOf(data, size);
  BidsFiles f;
  f.motion = p[0] == Absent ? std::string() : p[0];
  f.hasChannels = p[1] != Absent;
  f.channels = p[1];
  f.hasSidecar = p[2] != Absent;
  f.sidecar = p[2];
  f.hasRootSidecar = p[3] != Absent;
  f.rootSidecar = p[3];
  f.hasRootChannels = p[4] != Absent;
  f.rootChannels = p[4];
  f.motionName = p[5] == Absent ? std::string() : p[5];
  runBids(f);
  return 0;
}
