// SPDX-License-Identifier: BSD-3-Clause
// broad_eval: fast evaluation of the Core fusion methods on BROAD trials
// converted to Motion-BIDS (Scripts/convert_broad_to_bids.py), for checking
// the metric pipeline and studying parameters without ParaView. The accepted
// figures come from Benchmarks/bench_broad.py (the ParaView pipeline).
//
//   broad_eval BIDSDIR METHOD [key=value ...]
// METHOD: vqf | vqfoffline | madgwick | mahony; keys: the VQFParams fields
// (tauAcc, tauMag, restBiasEstEnabled, ...), beta (Madgwick), kp, ki (Mahony),
// 6d=1 (no magnetometer).
// Metrics as BROAD defines them: e = q_est (x) q_ref^-1 (earth frame), total
// 2 acos|e_w|, heading 2 atan|e_z / e_w|, inclination 2 acos sqrt(e_w^2 + e_z^2);
// RMSE over the samples of the movement mask; the mean of the trials' RMSEs.
#include "imu/fusion/FusionClassic.h"
#include "imu/fusion/FusionVQF.h"
#include "imu/io/MotionBIDS.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace
{
const imu::Signal& need(const imu::SignalTable& t, const std::string& name, const std::string& file)
{
  const imu::Signal* s = t.find(name);
  if (!s)
  {
    throw std::runtime_error(file + ": no signal " + name);
  }
  return *s;
}

bool setParam(imu::fusion::VQFParams& p, const std::string& key, double v)
{
  std::map<std::string, double*> d = { { "tauAcc", &p.tauAcc }, { "tauMag", &p.tauMag },
    { "biasSigmaInit", &p.biasSigmaInit }, { "biasForgettingTime", &p.biasForgettingTime },
    { "biasClip", &p.biasClip }, { "biasSigmaMotion", &p.biasSigmaMotion },
    { "biasSigmaRest", &p.biasSigmaRest }, { "restMinT", &p.restMinT },
    { "restFilterTau", &p.restFilterTau }, { "restThGyr", &p.restThGyr },
    { "restThAcc", &p.restThAcc }, { "magCurrentTau", &p.magCurrentTau },
    { "magRefTau", &p.magRefTau }, { "magNormTh", &p.magNormTh }, { "magDipTh", &p.magDipTh },
    { "magNewTime", &p.magNewTime }, { "magNewFirstTime", &p.magNewFirstTime },
    { "magNewMinGyr", &p.magNewMinGyr }, { "magMinUndisturbedTime", &p.magMinUndisturbedTime },
    { "magMaxRejectionTime", &p.magMaxRejectionTime },
    { "magRejectionFactor", &p.magRejectionFactor }, { "magOutlierFloor", &p.magOutlierFloor },
    { "magDipRobustK", &p.magDipRobustK }, { "magDipRobustFloor", &p.magDipRobustFloor } };
  auto it = d.find(key);
  if (it != d.end())
  {
    *it->second = v;
    return true;
  }
  if (key == "restBiasEstEnabled")
  {
    p.restBiasEstEnabled = v != 0;
    return true;
  }
  if (key == "motionBiasEstEnabled")
  {
    p.motionBiasEstEnabled = v != 0;
    return true;
  }
  if (key == "magDistRejectionEnabled")
  {
    p.magDistRejectionEnabled = v != 0;
    return true;
  }
  return false;
}
} // namespace

int main(int argc, char** argv)
{
  if (argc < 3)
  {
    std::fprintf(
      stderr, "usage: broad_eval BIDSDIR vqf|vqfoffline|madgwick|mahony [key=value ...]\n");
    return 2;
  }
  const std::string dir = argv[1];
  const std::string method = argv[2];
  imu::fusion::VQFParams vp;
  imu::fusion::MadgwickParams mp;
  imu::fusion::MahonyParams hp;
  bool sixD = false;
  std::string dumpDir; // dump=DIR: per trial, t, total and heading error (deg) per sample
  for (int a = 3; a < argc; ++a)
  {
    const char* eq = std::strchr(argv[a], '=');
    if (!eq)
    {
      std::fprintf(stderr, "bad argument %s\n", argv[a]);
      return 2;
    }
    const std::string key(argv[a], static_cast<std::size_t>(eq - argv[a]));
    if (key == "dump")
    {
      dumpDir = eq + 1;
      continue;
    }
    const double v = std::atof(eq + 1);
    if (key == "beta")
      mp.beta = v;
    else if (key == "kp")
      hp.kp = v;
    else if (key == "ki")
      hp.ki = v;
    else if (key == "6d")
      sixD = v != 0;
    else if (!setParam(vp, key, v))
    {
      std::fprintf(stderr, "unknown key %s\n", key.c_str());
      return 2;
    }
  }
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir + "/sub-01/motion"))
  {
    const std::string f = e.path().string();
    if (f.find("_tracksys-imu_motion.tsv") != std::string::npos)
    {
      files.push_back(f);
    }
  }
  std::sort(files.begin(), files.end());
  double sumT = 0, sumH = 0, sumI = 0, seconds = 0;
  std::size_t samples = 0;
  std::printf("%-40s %7s %7s %7s\n", "trial", "total", "heading", "incl");
  for (const std::string& f : files)
  {
    std::string of = f;
    of.replace(of.find("tracksys-imu"), 12, "tracksys-optical");
    const imu::SignalTable imuT = imu::bids::read(f);
    const imu::SignalTable optT = imu::bids::read(of);
    const auto& gyr = need(imuT, "imu_GYRO", f).values;
    const auto& acc = need(imuT, "imu_ACCEL", f).values;
    const auto& mag = need(imuT, "imu_MAGN", f).values;
    const auto& ref = need(optT, "imu_ORNT", of).values;
    const auto& mov = need(optT, "imu_MISC", of).values;
    const std::size_t n = imuT.rows();
    imu::fusion::Samples s;
    s.n = n;
    s.time = imuT.time.data();
    s.gyr = gyr.data();
    s.acc = acc.data();
    s.mag = sixD ? nullptr : mag.data();
    std::vector<double> q(4 * n);
    const auto t0 = std::chrono::steady_clock::now();
    if (method == "vqf")
      imu::fusion::runVQF(s, vp, q.data());
    else if (method == "vqfoffline")
      imu::fusion::runVQFOffline(s, vp, q.data());
    else if (method == "madgwick")
      imu::fusion::runMadgwick(s, mp, q.data());
    else if (method == "mahony")
      imu::fusion::runMahony(s, hp, q.data());
    else
    {
      std::fprintf(stderr, "unknown method %s\n", method.c_str());
      return 2;
    }
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    samples += n;
    double st = 0, sh = 0, si = 0;
    std::size_t m = 0;
    std::string name = std::filesystem::path(f).filename().string();
    name = name.substr(12, name.find("_tracksys") - 12); // after "sub-01_task-"
    std::FILE* dump =
      dumpDir.empty() ? nullptr : std::fopen((dumpDir + "/" + name + ".csv").c_str(), "w");
    for (std::size_t i = 0; i < n; ++i)
    {
      if (!(mov[i] > 0.5))
      {
        continue;
      }
      const Eigen::Quaterniond qe(q[4 * i], q[4 * i + 1], q[4 * i + 2], q[4 * i + 3]);
      const Eigen::Quaterniond qr(ref[4 * i], ref[4 * i + 1], ref[4 * i + 2], ref[4 * i + 3]);
      const Eigen::Quaterniond e = qe * qr.inverse();
      const double w = std::abs(e.w());
      const double tot = 2.0 * std::acos(std::min(1.0, w));
      const double head = 2.0 * std::atan(std::abs(e.z() / e.w()));
      const double inc = 2.0 * std::acos(std::min(1.0, std::sqrt(e.w() * e.w() + e.z() * e.z())));
      if (!std::isfinite(tot) || !std::isfinite(head) || !std::isfinite(inc))
      {
        continue; // NaN reference (optical gap) inside the movement phase
      }
      if (dump)
      {
        std::fprintf(dump, "%.4f,%.4f,%.4f\n", imuT.time[i], tot * 57.29578, head * 57.29578);
      }
      st += tot * tot;
      sh += head * head;
      si += inc * inc;
      ++m;
    }
    const double k = 180.0 / M_PI;
    const double rt = k * std::sqrt(st / m), rh = k * std::sqrt(sh / m), ri = k * std::sqrt(si / m);
    if (dump)
    {
      std::fclose(dump);
    }
    std::printf("%-40s %7.2f %7.2f %7.2f\n", name.c_str(), rt, rh, ri);
    sumT += rt;
    sumH += rh;
    sumI += ri;
  }
  const double nf = double(files.size());
  std::printf("%-40s %7.2f %7.2f %7.2f\n", "MEAN", sumT / nf, sumH / nf, sumI / nf);
  std::printf("speed: %.2f M samples/s\n", samples / seconds * 1e-6);
  return 0;
}
