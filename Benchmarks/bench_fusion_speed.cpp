// SPDX-License-Identifier: BSD-3-Clause
// Benchmark (not a test): samples per second on one core of every orientation
// fusion method (imu::fusion::run) on 9-axis data, 100,000 samples at 100 Hz
// of a realistic motion with sensor noise: a sensor turned smoothly through
// all directions (sums of sines per axis, up to about 300 deg/s), with
// linear acceleration, gyroscope bias and white noise, magnetometer noise.
// Goals (issue 4): the default online method (VQF) >= 3.3 M samples/s/core,
// Trust >= 10 M; VQFOffline >= 1.2 M (at least the published VQF's offline
// 1.1 M on the same core, with its results unchanged to the bit).
//   build/bin/imu_bench_fusion            (built when Google Benchmark is found)
// The counter "samples/s" is per core (single-threaded runs).
#include "imu/fusion/Fusion.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

namespace
{
struct Data
{
  std::vector<double> t, gyr, acc, mag;
  imu::fusion::Samples samples() const
  {
    imu::fusion::Samples s;
    s.n = t.size();
    s.time = t.data();
    s.gyr = gyr.data();
    s.acc = acc.data();
    s.mag = mag.data();
    return s;
  }
};

/// The motion: body rates as sums of sines, integrated exactly enough (fine
/// substeps) to give the true orientation, from which gravity and field are
/// seen in sensor axes.
const Data& data()
{
  static const Data d = []
  {
    Data r;
    const std::size_t n = 100000;
    const double fs = 100.0, sub = 10.0;
    std::mt19937 gen(42);
    std::normal_distribution<double> N(0.0, 1.0);
    const Eigen::Vector3d bias(0.01, -0.007, 0.004); // rad/s
    const Eigen::Vector3d fieldE(0.0, 22.0, -42.0);  // uT, ENU
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    auto rate = [](double t)
    {
      return Eigen::Vector3d(2.5 * std::sin(0.9 * t) + 1.0 * std::sin(3.1 * t + 1.0),
        2.0 * std::sin(0.7 * t + 0.5) + 0.8 * std::sin(2.3 * t),
        3.0 * std::sin(0.5 * t + 2.0) + 0.6 * std::sin(4.0 * t));
    };
    for (std::size_t k = 0; k < n; ++k)
    {
      const double t = k / fs;
      if (k > 0)
      {
        for (int j = 0; j < sub; ++j)
        {
          const double tm = t - 1.0 / fs + (j + 0.5) / (fs * sub);
          q = (q * imu::fusion::quatFromRotationVector(rate(tm) / (fs * sub))).normalized();
        }
      }
      const Eigen::Vector3d w = rate(t) + bias + 0.003 * Eigen::Vector3d(N(gen), N(gen), N(gen));
      const Eigen::Vector3d linAcc(
        1.5 * std::sin(1.3 * t), 1.0 * std::cos(1.7 * t), 0.8 * std::sin(2.9 * t));
      const Eigen::Vector3d a = q.conjugate() * (Eigen::Vector3d(0, 0, 9.80665) + linAcc) +
        0.02 * Eigen::Vector3d(N(gen), N(gen), N(gen));
      const Eigen::Vector3d m =
        q.conjugate() * fieldE + 0.3 * Eigen::Vector3d(N(gen), N(gen), N(gen));
      r.t.push_back(t);
      r.gyr.insert(r.gyr.end(), { w.x(), w.y(), w.z() });
      r.acc.insert(r.acc.end(), { a.x(), a.y(), a.z() });
      r.mag.insert(r.mag.end(), { m.x(), m.y(), m.z() });
    }
    return r;
  }();
  return d;
}

void BM_Fusion(benchmark::State& state)
{
  const auto method = static_cast<imu::fusion::Method>(state.range(0));
  const Data& d = data();
  const imu::fusion::Samples s = d.samples();
  std::vector<double> out(4 * s.n);
  for (auto _ : state)
  {
    imu::fusion::run(method, s, imu::fusion::MethodParams(), out.data());
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetLabel(imu::fusion::methodName(method));
  state.counters["samples/s"] =
    benchmark::Counter(static_cast<double>(s.n), benchmark::Counter::kIsIterationInvariantRate);
}
} // namespace

BENCHMARK(BM_Fusion)
  ->Arg(static_cast<int>(imu::fusion::Method::Trust))
  ->Arg(static_cast<int>(imu::fusion::Method::Madgwick))
  ->Arg(static_cast<int>(imu::fusion::Method::Mahony))
  ->Arg(static_cast<int>(imu::fusion::Method::VQF))
  ->Arg(static_cast<int>(imu::fusion::Method::VQFOffline))
  ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
