// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: the Motion-BIDS sidecar (motion.json) and its inheritance.
// The input is the sidecar next to the data file; a second part, when
// present, is the inherited sidecar at the dataset root (merged, the nearer
// one overriding). The TSV files are fixed and valid, so every input reaches
// the JSON reading, the field conversion and the sampling-frequency checks
// against channels.tsv (which lists 100 Hz for its first channel only, so a
// sidecar's SamplingFrequency is compared with it). Checks: BidsHarness.h.
// Mutations: JSON trees (JsonMutator.h) with the sidecar's keys.
#include "BidsHarness.h"
#include "FuzzTarget.h"
#include "JsonMutator.h"

#include <string>
#include <vector>

namespace
{
using namespace imu::fuzz;

const JsonMutator& jsonMutator()
{
  static const JsonMutator m(
    { "SamplingFrequency", "TaskName", "TrackingSystemName", "Manufacturer",
      "ManufacturersModelName", "RecordingDuration", "MotionChannelCount", "ACCELChannelCount",
      "GYROChannelCount", "SoftwareVersions", "TaskDescription", "Instructions", "MissingValues",
      "SamplingFrequencyEffective" },
    { "n/a", "walk", "imu", "Xsens", "fuzz", "100", "" },
    { "{\"SamplingFrequency\": 100, \"TaskName\": \"walk\", \"TrackingSystemName\": \"imu\"}",
      "{\"SamplingFrequency\": \"n/a\"}", "[100]", "{\"SamplingFrequency\": 100.0000000001}" });
  return m;
}

const char* const Motion = "0.5\t1\t2\n0.25\tn/a\t-3e-5\n-0\t1e300\t4.9e-324\n1\t2\t3\n";
const char* const Channels = "name\tcomponent\ttype\ttracked_point\tunits\tsampling_frequency\n"
                             "pelvis_ACCEL_x\tx\tACCEL\tpelvis\tm/s^2\t100\n"
                             "pelvis_ACCEL_y\ty\tACCEL\tpelvis\tg\tn/a\n"
                             "pelvis_GYRO_x\tx\tGYRO\tpelvis\tdeg/s\tn/a\n";
}

std::size_t imuFuzzMutate(std::uint8_t* data, std::size_t size, std::size_t maxSize, unsigned seed)
{
  Rng rng(seed);
  std::vector<std::string> p = splitParts(data, size);
  const std::size_t budget = maxSize > size ? maxSize - size : 0;
  if (p.size() == 1 && rng.oneIn(20))
  {
    p.push_back("{\"SamplingFrequency\": 100}");
  }
  else if (p.size() > 1 && rng.oneIn(20))
  {
    p.resize(1);
  }
  else
  {
    std::string& part = p[rng.below(p.size())];
    part = jsonMutator().mutate(part, part.size() + budget, rng);
  }
  const std::size_t n = emit(joinParts(p), data, maxSize);
  return n ? n
           : emit(mutateBytes(std::string(reinterpret_cast<const char*>(data), size), maxSize, rng),
               data, maxSize);
}

IMU_FUZZ_TARGET(64 * 1024, imu::fuzz::partsCrossOver)

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  const std::vector<std::string> p = splitParts(data, size);
  BidsFiles f;
  f.motion = Motion;
  f.channels = Channels;
  f.sidecar = p[0];
  f.hasRootSidecar = p.size() > 1;
  f.rootSidecar = p.size() > 1 ? p[1] : std::string();
  runBids(f);
  return 0;
}
