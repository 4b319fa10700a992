// SPDX-License-Identifier: BSD-3-Clause
// Benchmark (not a test) of the Core kernel alone, without VTK: zero-phase
// Butterworth (imu::sosfiltfiltChannels) of 16 sensors x 9 channels x 1 hour at
// 148 Hz (76.7 M values, channel-major as scipy's (144, n) array), one core.
// Compare with the scipy figure printed by bench_butterworth.py on the same
// machine. Build and run:
//   g++ -O3 -DNDEBUG -std=c++17 -I Core/include Benchmarks/bench_butterworth.cpp
//   Core/src/conditioning/Butterworth.cpp -o /tmp/bench_butterworth /tmp/bench_butterworth [order]
//   [cutoff]
#include "imu/conditioning/Butterworth.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

int main(int argc, char** argv)
{
  const int order = argc > 1 ? std::atoi(argv[1]) : 2;
  const double cutoff = argc > 2 ? std::atof(argv[2]) : 1.0;
  const double fs = 148.0;
  const std::size_t n = static_cast<std::size_t>(3600 * fs), channels = 16 * 9;
  std::vector<std::vector<double>> x(channels, std::vector<double>(n));
  std::mt19937 gen(1);
  std::normal_distribution<double> dist;
  for (auto& c : x)
  {
    for (auto& v : c)
    {
      v = dist(gen);
    }
  }
  std::vector<const double*> in;
  std::vector<double*> out;
  for (auto& c : x)
  {
    in.push_back(c.data());
    out.push_back(c.data());
  }
  const auto sos = imu::butterworthSos(order, imu::FilterBand::LowPass, cutoff, 0.0, fs);
  const auto t0 = std::chrono::steady_clock::now();
  imu::sosfiltfiltChannels(sos, in.data(), out.data(), channels, n);
  const auto t1 = std::chrono::steady_clock::now();
  std::printf("imu::sosfiltfiltChannels, %zu channels x %zu samples (%.1f M values), order %d, %g "
              "Hz: %.3f s\n",
    channels, n, channels * n / 1e6, order, cutoff, std::chrono::duration<double>(t1 - t0).count());
  return 0;
}
