// SPDX-License-Identifier: BSD-3-Clause
// Benchmark (not a test): the figures behind the defaults of the magnetometer
// check (imu/fusion/MagnetometerCheck.h, issue 13): per sensor the field
// norm's relative spread and the dip's spread over a trial, for
//   - the virtual subject, task C (hip flexion: the feet leave the floor) and
//     task A, seeds 1-3, default sensor errors without hard/soft iron (a
//     calibrated sensor): in the earth's field, and with a 40 uT disturbance
//     within 0.35 m of a point 0.25 m below the floor (the feet only);
//   - the same with the default (uncalibrated) hard and soft iron;
//   - the BROAD trials (real sensors; trials 30 and 33 with a magnet) when
//     their Motion-BIDS folder is given.
//   g++ -O2 -std=c++17 -ICore/include -I/usr/include/eigen3 Benchmarks/magnetometer_check.cpp \
//     build/Core/libimu_sim.a build/Core/libimu_body.a build/Core/libimu_io.a \
//     build/Core/libimu_fusion.a build/Core/libimu_conditioning.a build/Core/libimu_base.a \
//     -o /tmp/magnetometer_check && /tmp/magnetometer_check [BROAD-BIDS-folder]
#include "imu/fusion/MagnetometerCheck.h"
#include "imu/io/MotionBIDS.h"
#include "imu/sim/VirtualSubject.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

using namespace imu;

namespace
{
void virtualSubject(const char* label, sim::Task task, bool disturbed, bool calibrated)
{
  for (unsigned seed : { 1u, 2u, 3u })
  {
    sim::Options o;
    o.task = task;
    o.repetitions = 3;
    o.seed = seed;
    o.headingDeg = 25.0;
    if (calibrated)
    {
      o.errors.magHardIronStd = 0.0;
      o.errors.magSoftIronStd = 0.0;
    }
    if (disturbed)
    {
      o.magnetic.disturbance = Eigen::Vector3d(40.0, 0.0, 0.0);
      o.magnetic.disturbanceCentre = Eigen::Vector3d(0.0, 0.0, -0.25);
      o.magnetic.disturbanceRadius = 0.35;
    }
    const sim::Result r = sim::simulate(o);
    std::printf("%s, seed %u:\n", label, seed);
    std::vector<fusion::Samples> sensors;
    for (const auto& tr : r.truth)
    {
      fusion::Samples s;
      s.n = r.imu.time.size();
      s.time = r.imu.time.data();
      s.gyr = r.imu.find(tr.point + "_GYRO")->values.data();
      s.acc = r.imu.find(tr.point + "_ACCEL")->values.data();
      s.mag = r.imu.find(tr.point + "_MAGN")->values.data();
      sensors.push_back(s);
    }
    const std::vector<fusion::MagnetometerCheck> checks = fusion::checkMagnetometers(sensors);
    for (std::size_t i = 0; i < checks.size(); ++i)
    {
      const fusion::MagnetometerCheck& c = checks[i];
      std::printf("  %-18s %-8s %s%s%s\n", r.truth[i].point.c_str(),
        c.usable ? "usable" : "UNUSABLE", c.figures().c_str(), c.usable ? "" : ": ",
        c.reason.c_str());
    }
  }
}

void broad(const std::string& dir)
{
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir + "/sub-01/motion"))
  {
    if (e.path().string().find("_tracksys-imu_motion.tsv") != std::string::npos)
    {
      files.push_back(e.path().string());
    }
  }
  std::sort(files.begin(), files.end());
  std::printf("BROAD trials (%s):\n", dir.c_str());
  for (const auto& f : files)
  {
    const SignalTable t = bids::read(f);
    fusion::Samples s;
    s.n = t.rows();
    s.time = t.time.data();
    s.gyr = t.find("imu_GYRO")->values.data();
    s.acc = t.find("imu_ACCEL")->values.data();
    s.mag = t.find("imu_MAGN")->values.data();
    const fusion::MagnetometerCheck c = fusion::checkMagnetometer(s);
    std::string name = std::filesystem::path(f).filename().string();
    name = name.substr(12, name.find("_tracksys") - 12);
    std::printf("  %-32s %-8s %s%s%s\n", name.c_str(), c.usable ? "usable" : "UNUSABLE",
      c.figures().c_str(), c.usable ? "" : ": ", c.reason.c_str());
  }
}
} // namespace

int main(int argc, char** argv)
{
  virtualSubject("task C, earth's field, calibrated", sim::Task::HipFlexion, false, true);
  virtualSubject("task C, feet disturbed, calibrated", sim::Task::HipFlexion, true, true);
  virtualSubject("task A, feet disturbed, calibrated", sim::Task::ShoulderAbduction, true, true);
  virtualSubject("task C, earth's field, uncalibrated", sim::Task::HipFlexion, false, false);
  if (argc > 1)
  {
    broad(argv[1]);
  }
  return 0;
}
