// SPDX-License-Identifier: BSD-3-Clause
// Benchmark (not a test): a fusion method's parameters on the virtual subject, the
// second criterion of the defaults (issue 13) beside BROAD (Benchmarks/broad_loo.py).
// Seeds 1-3 x tasks A, B, C (3 repetitions, 60 Hz, heading 25 deg, the default
// sensor errors without magnetometer hard/soft iron: the filter does not
// calibrate); RMSE over all 16 sensors and samples against the ground truth:
// total angle with the magnetometer (9D), inclination without (6D); printed as
// the mean over the 9 trials. With floor=<uT> a field of that strength (east) is added
// near the floor (MagneticEnvironment::floorDisturbance, 0.2 m), which the feet see.
//   g++ -O2 -std=c++17 -ICore/include -I/usr/include/eigen3 Benchmarks/fusion_virtual_subject.cpp \
//     build/Core/libimu_sim.a build/Core/libimu_body.a build/Core/libimu_io.a \
//     build/Core/libimu_fusion.a build/Core/libimu_conditioning.a build/Core/libimu_base.a \
//     -o /tmp/fusion_vs && /tmp/fusion_vs [method=mahony|vqf|vqfoffline] [kp=0.7] [ki=0.3]
//     [clip=rad/s] [magDipTh=deg] [floor=uT]
#include "imu/base/Constants.h"
#include "imu/fusion/FusionClassic.h"
#include "imu/fusion/FusionVQF.h"
#include "imu/sim/VirtualSubject.h"
#include <cstdio>
#include <cstdlib>
#include <string>
using namespace imu;
using namespace imu::fusion;
int main(int argc, char** argv)
{
  MahonyParams p;
  VQFParams vp;
  std::string method = "mahony";
  double floorField = 0.0;
  for (int a = 1; a < argc; ++a)
  {
    std::string s = argv[a];
    auto e = s.find('=');
    double v = atof(s.c_str() + e + 1);
    std::string k = s.substr(0, e);
    if (k == "kp")
      p.kp = v;
    else if (k == "ki")
      p.ki = v;
    else if (k == "clip")
      p.biasClip = v;
    else if (k == "magDipTh")
      vp.magDipTh = v;
    else if (k == "magDipRobustK")
      vp.magDipRobustK = v;
    else if (k == "floor")
      floorField = v;
    else if (k == "method")
      method = s.substr(e + 1);
    else
    {
      std::fprintf(stderr, "unknown key %s\n", k.c_str());
      return 2;
    }
  }
  double tot[2] = { 0, 0 };
  int runs = 0;
  for (unsigned seed : { 1u, 2u, 3u })
    for (sim::Task task :
      { sim::Task::ShoulderAbduction, sim::Task::ElbowFlexion, sim::Task::HipFlexion })
    {
      sim::Options o;
      o.task = task;
      o.repetitions = 3;
      o.seed = seed;
      o.headingDeg = 25.0;
      o.errors.magHardIronStd = 0.0;
      o.errors.magSoftIronStd = 0.0;
      o.magnetic.floorDisturbance =
        Eigen::Vector3d(floorField, 0.0, 0.0); // east: turns the heading
      const sim::Result r = sim::simulate(o);
      for (int withMag = 1; withMag >= 0; --withMag)
      {
        double sum = 0;
        std::size_t count = 0;
        for (const auto& tr : r.truth)
        {
          Samples s;
          s.n = r.imu.time.size();
          s.time = r.imu.time.data();
          s.gyr = r.imu.find(tr.point + "_GYRO")->values.data();
          s.acc = r.imu.find(tr.point + "_ACCEL")->values.data();
          s.mag = withMag ? r.imu.find(tr.point + "_MAGN")->values.data() : nullptr;
          const auto& truth = r.orientation.find(tr.point + "_ORNT")->values;
          std::vector<double> q(4 * s.n);
          if (method == "vqf")
            runVQF(s, vp, q.data());
          else if (method == "vqfoffline")
            runVQFOffline(s, vp, q.data());
          else
            runMahony(s, p, q.data());
          for (std::size_t k = 0; k < s.n; ++k)
          {
            Eigen::Quaterniond e(q[4 * k], q[4 * k + 1], q[4 * k + 2], q[4 * k + 3]),
              t(truth[4 * k], truth[4 * k + 1], truth[4 * k + 2], truth[4 * k + 3]);
            double d;
            if (withMag)
              d = angleBetween(e, t) / kDeg;
            else
            {
              Eigen::Vector3d ue = e.conjugate() * Eigen::Vector3d::UnitZ(),
                              ut = t.conjugate() * Eigen::Vector3d::UnitZ();
              d = std::atan2(ue.cross(ut).norm(), ue.dot(ut)) / kDeg;
            }
            sum += d * d;
            ++count;
          }
        }
        tot[withMag] += std::sqrt(sum / count);
      }
      ++runs;
    }
  std::printf(
    "virtual subject (3 seeds x tasks A B C): %s 9D RMSE %.2f deg, 6D inclination %.2f deg\n",
    method.c_str(), tot[1] / runs, tot[0] / runs);
}
