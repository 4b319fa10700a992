// SPDX-License-Identifier: BSD-3-Clause
// Sensor calibration algorithms; the mathematics is documented in
// imu/conditioning/Calibration.h. The JSON file format is in CalibrationJson.cpp.
#include "imu/conditioning/Calibration.h"

#include "imu/base/Text.h"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <exception>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

namespace imu
{
namespace calib
{

namespace
{
const double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string num(double v, int precision = 4)
{
  return text::number(v, precision);
}

bool finiteRow(const double* p)
{
  return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}

Eigen::Vector3d row3(const double* p)
{
  return Eigen::Vector3d(p[0], p[1], p[2]);
}

/// Per-axis min/max, residual and coverage of a correction over samples.
void summarise(const std::vector<Eigen::Vector3d>& m, const MagnetometerOptions& options,
  MagnetometerCalibration& c)
{
  c.minimum = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  c.maximum = -c.minimum;
  std::vector<Eigen::Vector3d> corrected;
  corrected.reserve(m.size());
  double sq = 0.0;
  for (const auto& v : m)
  {
    c.minimum = c.minimum.cwiseMin(v);
    c.maximum = c.maximum.cwiseMax(v);
    corrected.push_back(c.matrix * (v - c.offset));
    const double d = corrected.back().norm() - c.fieldMagnitude;
    sq += d * d;
  }
  c.residual = m.empty() ? 0.0 : std::sqrt(sq / static_cast<double>(m.size()));
  c.coverage = sphereCoverage(corrected, options.coverageBands, options.coverageSectors);
  c.samples = m.size();
}

std::vector<Eigen::Vector3d> finiteOnly(const std::vector<Eigen::Vector3d>& m)
{
  std::vector<Eigen::Vector3d> out;
  out.reserve(m.size());
  for (const auto& v : m)
  {
    if (v.allFinite())
    {
      out.push_back(v);
    }
  }
  return out;
}
}

std::string methodName(MagnetometerMethod m)
{
  switch (m)
  {
    case MagnetometerMethod::MinMax:
      return "MinMax";
    case MagnetometerMethod::Ellipsoid:
      return "Ellipsoid";
    default:
      return "None";
  }
}

std::string methodName(GyroscopeMethod m)
{
  switch (m)
  {
    case GyroscopeMethod::AutoStill:
      return "AutoStill";
    case GyroscopeMethod::TimeWindow:
      return "TimeWindow";
    default:
      return "None";
  }
}

std::string methodName(AccelerometerMethod m)
{
  return m == AccelerometerMethod::MultiPosition ? "MultiPosition" : "None";
}

bool parseMethod(const std::string& name, MagnetometerMethod& m)
{
  for (auto v :
    { MagnetometerMethod::None, MagnetometerMethod::MinMax, MagnetometerMethod::Ellipsoid })
  {
    if (methodName(v) == name)
    {
      m = v;
      return true;
    }
  }
  return false;
}

bool parseMethod(const std::string& name, GyroscopeMethod& m)
{
  for (auto v : { GyroscopeMethod::None, GyroscopeMethod::AutoStill, GyroscopeMethod::TimeWindow })
  {
    if (methodName(v) == name)
    {
      m = v;
      return true;
    }
  }
  return false;
}

bool parseMethod(const std::string& name, AccelerometerMethod& m)
{
  for (auto v : { AccelerometerMethod::None, AccelerometerMethod::MultiPosition })
  {
    if (methodName(v) == name)
    {
      m = v;
      return true;
    }
  }
  return false;
}

const SensorCalibration* Calibration::find(const std::string& point) const
{
  for (const auto& s : this->sensors)
  {
    if (s.point == point)
    {
      return &s;
    }
  }
  return nullptr;
}

// ---------------------------------------------------------------------------
// Still detection: centred moving windows evaluated in O(1) per sample with
// prefix sums (of |w|, of |a| - ref and its square, and of invalid samples).
StillDetection detectStill(const double* gyro, const double* accel, std::size_t begin,
  std::size_t end, double fs, const StillOptions& options)
{
  StillDetection out;
  if (end <= begin || !(fs > 0.0) || !std::isfinite(fs))
  {
    return out;
  }
  const std::size_t n = end - begin;
  std::vector<double> pg(n + 1, 0.0), pa(n + 1, 0.0), pa2(n + 1, 0.0);
  std::vector<std::size_t> pbad(n + 1, 0);
  // Reference subtracted from |a| so that the sums of squares stay small
  // (variance from prefix sums loses precision on large means).
  double ref = 0.0;
  if (accel)
  {
    for (std::size_t i = 0; i < n; ++i)
    {
      const double* a = accel + 3 * (begin + i);
      if (finiteRow(a))
      {
        ref = row3(a).norm();
        break;
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i)
  {
    const double* w = gyro + 3 * (begin + i);
    bool bad = !finiteRow(w);
    double g = bad ? 0.0 : row3(w).norm();
    double an = 0.0;
    if (accel)
    {
      const double* a = accel + 3 * (begin + i);
      if (finiteRow(a))
      {
        an = row3(a).norm() - ref;
      }
      else
      {
        bad = true;
      }
    }
    if (bad)
    {
      g = 0.0;
      an = 0.0;
    }
    pg[i + 1] = pg[i] + g;
    pa[i + 1] = pa[i] + an;
    pa2[i + 1] = pa2[i] + an * an;
    pbad[i + 1] = pbad[i] + (bad ? 1 : 0);
  }
  const std::size_t half =
    static_cast<std::size_t>(std::max(1.0, std::round(options.window * fs / 2.0)));
  out.still.assign(n, 0);
  out.gyroMeanNorm.assign(n, kNaN);
  out.accelNormStd.assign(n, kNaN);
  for (std::size_t i = 0; i < n; ++i)
  {
    const std::size_t lo = i >= half ? i - half : 0;
    const std::size_t hi = std::min(n, i + half + 1);
    if (pbad[hi] - pbad[lo] > 0)
    {
      continue;
    }
    const double cnt = static_cast<double>(hi - lo);
    const double meanG = (pg[hi] - pg[lo]) / cnt;
    double stdA = 0.0;
    if (accel)
    {
      const double meanA = (pa[hi] - pa[lo]) / cnt;
      stdA = std::sqrt(std::max(0.0, (pa2[hi] - pa2[lo]) / cnt - meanA * meanA));
    }
    out.gyroMeanNorm[i] = meanG;
    out.accelNormStd[i] = stdA;
    out.still[i] = (meanG < options.gyroThreshold && stdA < options.accelThreshold) ? 1 : 0;
  }
  std::size_t i = 0;
  while (i < n)
  {
    if (!out.still[i])
    {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < n && out.still[j])
    {
      ++j;
    }
    const double duration = static_cast<double>(j - i) / fs;
    out.longestStill = std::max(out.longestStill, duration);
    if (duration >= options.minimumDuration - 1e-9)
    {
      out.segments.emplace_back(i, j);
    }
    i = j;
  }
  return out;
}

// ---------------------------------------------------------------------------
double sphereCoverage(const std::vector<Eigen::Vector3d>& v, int bands, int sectors)
{
  if (bands < 1 || sectors < 1)
  {
    return 0.0;
  }
  std::vector<unsigned char> hit(static_cast<std::size_t>(bands) * sectors, 0);
  std::size_t count = 0;
  for (const auto& x : v)
  {
    const double r = x.norm();
    if (!std::isfinite(r) || r <= 0.0)
    {
      continue;
    }
    const Eigen::Vector3d d = x / r;
    // Equal heights in z are equal areas (Archimedes), equal longitudes too.
    int band = static_cast<int>(std::floor((d.z() + 1.0) / 2.0 * bands));
    int sector =
      static_cast<int>(std::floor((std::atan2(d.y(), d.x()) + M_PI) / (2.0 * M_PI) * sectors));
    band = std::min(std::max(band, 0), bands - 1);
    sector = std::min(std::max(sector, 0), sectors - 1);
    unsigned char& h = hit[static_cast<std::size_t>(band) * sectors + sector];
    if (!h)
    {
      h = 1;
      ++count;
    }
  }
  return static_cast<double>(count) / static_cast<double>(hit.size());
}

// ---------------------------------------------------------------------------
MagnetometerCalibration fitMinMax(
  const std::vector<Eigen::Vector3d>& raw, const MagnetometerOptions& options)
{
  const auto m = finiteOnly(raw);
  if (m.size() < 2)
  {
    throw CalibrationError(
      "min/max needs at least 2 finite magnetometer samples, got " + std::to_string(m.size()));
  }
  MagnetometerCalibration c;
  c.method = MagnetometerMethod::MinMax;
  Eigen::Vector3d lo = m.front(), hi = m.front();
  for (const auto& v : m)
  {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  c.offset = 0.5 * (lo + hi);
  c.matrix.setIdentity();
  if (options.fieldMagnitude > 0.0)
  {
    c.fieldMagnitude = options.fieldMagnitude;
  }
  else
  {
    double sum = 0.0;
    for (const auto& v : m)
    {
      sum += (v - c.offset).norm();
    }
    c.fieldMagnitude = sum / static_cast<double>(m.size());
  }
  summarise(m, options, c);
  return c;
}

MagnetometerCalibration fitEllipsoid(
  const std::vector<Eigen::Vector3d>& raw, const MagnetometerOptions& options)
{
  const auto m = finiteOnly(raw);
  if (m.size() < 10)
  {
    throw CalibrationError("the ellipsoid fit needs at least 10 finite magnetometer samples, got " +
      std::to_string(m.size()));
  }
  // Normalise: centre on the mean, scale by the RMS distance.
  Eigen::Vector3d mu = Eigen::Vector3d::Zero();
  for (const auto& v : m)
  {
    mu += v;
  }
  mu /= static_cast<double>(m.size());
  double s2 = 0.0;
  for (const auto& v : m)
  {
    s2 += (v - mu).squaredNorm();
  }
  const double s = std::sqrt(s2 / static_cast<double>(m.size()));
  if (!(s > 0.0))
  {
    throw CalibrationError("the magnetometer samples are all equal");
  }
  // Normal matrix D^T D of the design matrix, accumulated row by row.
  Eigen::Matrix<double, 10, 10> N = Eigen::Matrix<double, 10, 10>::Zero();
  for (const auto& v : m)
  {
    const Eigen::Vector3d u = (v - mu) / s;
    Eigen::Matrix<double, 10, 1> d;
    d << u.x() * u.x(), u.y() * u.y(), u.z() * u.z(), 2.0 * u.x() * u.y(), 2.0 * u.x() * u.z(),
      2.0 * u.y() * u.z(), 2.0 * u.x(), 2.0 * u.y(), 2.0 * u.z(), 1.0;
    N.noalias() += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 10, 10>> es(N);
  if (es.info() != Eigen::Success)
  {
    throw CalibrationError("the ellipsoid fit's eigen decomposition failed");
  }
  const Eigen::Matrix<double, 10, 1> p = es.eigenvectors().col(0); // smallest eigenvalue
  Eigen::Matrix3d A;
  A << p[0], p[3], p[4], p[3], p[1], p[5], p[4], p[5], p[2];
  const Eigen::Vector3d beta(p[6], p[7], p[8]);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> ea(A);
  const double amax = ea.eigenvalues().cwiseAbs().maxCoeff();
  if (!(amax > 0.0) || ea.eigenvalues().cwiseAbs().minCoeff() < 1e-9 * amax)
  {
    throw CalibrationError(
      "the fitted quadric is degenerate (not an ellipsoid): the recording does "
      "not turn the sensor through enough directions");
  }
  const Eigen::Vector3d c = -A.ldlt().solve(beta);
  const double k = c.dot(A * c) - p[9];
  const Eigen::Matrix3d Mu = A / k;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> em(Mu);
  const Eigen::Vector3d lambda = em.eigenvalues(); // ascending
  if (!std::isfinite(k) || !(lambda.minCoeff() > 0.0))
  {
    throw CalibrationError("the fitted quadric is not an ellipsoid (eigenvalues " + num(lambda[0]) +
      ", " + num(lambda[1]) + ", " + num(lambda[2]) +
      "): the recording does not turn the sensor through enough directions");
  }
  const double ratio = std::sqrt(lambda[2] / lambda[0]);
  if (ratio > options.maximumAxisRatio)
  {
    throw CalibrationError("the fitted ellipsoid's semi-axes differ by a factor " + num(ratio) +
      " (more than " + num(options.maximumAxisRatio) +
      "): degenerate fit, the recording does not turn the sensor through enough directions");
  }
  MagnetometerCalibration out;
  out.method = MagnetometerMethod::Ellipsoid;
  out.offset = mu + s * c;
  // Semi-axes in uT are s / sqrt(lambda).
  const Eigen::Vector3d axes = s * lambda.cwiseSqrt().cwiseInverse();
  out.fieldMagnitude =
    options.fieldMagnitude > 0.0 ? options.fieldMagnitude : std::cbrt(axes[0] * axes[1] * axes[2]);
  // S = R M^(1/2), M = Mu / s^2: symmetric square root by eigen decomposition.
  out.matrix = em.eigenvectors() * (out.fieldMagnitude * axes.cwiseInverse()).asDiagonal() *
    em.eigenvectors().transpose();
  summarise(m, options, out);
  return out;
}

// ---------------------------------------------------------------------------
AccelerometerCalibration fitAccelerometer(
  const std::vector<Eigen::Vector3d>& rawMeans, double gravity)
{
  const auto means = finiteOnly(rawMeans);
  if (means.size() < 6)
  {
    throw CalibrationError(
      "the multi-position accelerometer fit needs at least 6 still positions, found " +
      std::to_string(means.size()));
  }
  if (!(gravity > 0.0))
  {
    throw CalibrationError("gravity must be > 0 m/s^2, got " + num(gravity));
  }
  // The positions must point in directions spanning 3D.
  Eigen::MatrixXd dirs(means.size(), 3);
  for (std::size_t i = 0; i < means.size(); ++i)
  {
    const double r = means[i].norm();
    if (!(r > 0.0))
    {
      throw CalibrationError("a still position has zero mean acceleration");
    }
    dirs.row(static_cast<Eigen::Index>(i)) = means[i].transpose() / r;
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(dirs);
  const double spread = svd.singularValues()[2] / std::sqrt(static_cast<double>(means.size()));
  if (spread < 0.2)
  {
    throw CalibrationError(
      "the still positions do not point in enough different directions (spread " + num(spread) +
      " < 0.2): hold the sensor with each axis up and down");
  }
  // Gauss-Newton on r_i = |k o (a_i - b)| - g, x = (k, b).
  Eigen::Vector3d k = Eigen::Vector3d::Ones(), b = Eigen::Vector3d::Zero();
  const Eigen::Index n = static_cast<Eigen::Index>(means.size());
  bool converged = false;
  for (int it = 0; it < 100 && !converged; ++it)
  {
    Eigen::MatrixXd J(n, 6);
    Eigen::VectorXd r(n);
    for (Eigen::Index i = 0; i < n; ++i)
    {
      const Eigen::Vector3d d = means[i] - b;
      const Eigen::Vector3d v = k.cwiseProduct(d);
      const double nv = v.norm();
      r[i] = nv - gravity;
      for (int j = 0; j < 3; ++j)
      {
        J(i, j) = v[j] * d[j] / nv;
        J(i, 3 + j) = -k[j] * v[j] / nv;
      }
    }
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(J);
    if (qr.rank() < 6)
    {
      throw CalibrationError(
        "the still positions do not determine offset and scale of all three axes");
    }
    const Eigen::VectorXd dx = qr.solve(-r);
    k += dx.head<3>();
    b += dx.tail<3>();
    converged = dx.norm() < 1e-12 * (1.0 + k.norm() + b.norm() / gravity);
  }
  if (!k.allFinite() || !b.allFinite() || k.minCoeff() <= 0.0)
  {
    throw CalibrationError("the multi-position accelerometer fit did not converge");
  }
  AccelerometerCalibration out;
  out.method = AccelerometerMethod::MultiPosition;
  out.offset = b;
  out.matrix = k.asDiagonal();
  out.gravity = gravity;
  out.positions = static_cast<int>(n);
  double sq = 0.0;
  for (const auto& a : means)
  {
    const double d = (out.matrix * (a - b)).norm() - gravity;
    sq += d * d;
  }
  out.residual = std::sqrt(sq / static_cast<double>(n));
  return out;
}

// ---------------------------------------------------------------------------
namespace
{
std::vector<Eigen::Vector3d> rowsOf(const Signal& s, std::size_t begin, std::size_t end)
{
  std::vector<Eigen::Vector3d> v;
  v.reserve(end - begin);
  for (std::size_t r = begin; r < end; ++r)
  {
    v.emplace_back(s.at(r, 0), s.at(r, 1), s.at(r, 2));
  }
  return v;
}

const Signal* find3(const SignalTable& t, const std::string& point, const std::string& type)
{
  const Signal* s = t.find(point + "_" + type);
  return (s && s->components() == 3 && s->values.size() >= 3 * t.rows()) ? s : nullptr;
}
}

Calibration calibrate(const SignalTable& rec, const Options& options,
  const ProgressFunction& progress, const ParallelFor& parallel)
{
  const std::size_t N = rec.rows();
  if (N == 0)
  {
    throw CalibrationError("the calibration recording has no samples");
  }
  for (std::size_t i = 0; i < N; ++i)
  {
    if (!std::isfinite(rec.time[i]) || (i > 0 && rec.time[i] < rec.time[i - 1]))
    {
      throw CalibrationError(
        "the calibration recording's time column is not finite and non-decreasing at row " +
        std::to_string(i) + " (t = " + num(rec.time[i], 10) + " s)");
    }
  }
  double fs = rec.samplingFrequency;
  if (!(fs > 0.0) || !std::isfinite(fs))
  {
    fs = N > 1 && rec.time.back() > rec.time.front()
      ? static_cast<double>(N - 1) / (rec.time.back() - rec.time.front())
      : kNaN;
  }
  const bool needStill = options.gyroscope != GyroscopeMethod::None ||
    options.accelerometer != AccelerometerMethod::None;
  if (needStill && !(fs > 0.0))
  {
    throw CalibrationError(
      "the calibration recording has no sampling frequency and no time span to derive it from");
  }
  std::size_t wBegin = 0, wEnd = N;
  if (options.gyroscope == GyroscopeMethod::TimeWindow)
  {
    if (!(options.windowEnd > options.windowStart))
    {
      throw CalibrationError("the gyroscope-bias time window [" + num(options.windowStart) + ", " +
        num(options.windowEnd) + "] s is empty (end must be after start)");
    }
    wBegin =
      std::lower_bound(rec.time.begin(), rec.time.end(), options.windowStart) - rec.time.begin();
    wEnd = std::upper_bound(rec.time.begin(), rec.time.end(), options.windowEnd) - rec.time.begin();
    if (wEnd <= wBegin)
    {
      throw CalibrationError("the gyroscope-bias time window [" + num(options.windowStart) + ", " +
        num(options.windowEnd) + "] s holds no sample (the recording spans [" +
        num(rec.time.front()) + ", " + num(rec.time.back()) + "] s)");
    }
  }

  // Tracked points with calibratable signals, in order of appearance.
  std::vector<std::string> points;
  for (const auto& s : rec.signals)
  {
    if ((s.type == "MAGN" || s.type == "GYRO" || s.type == "ACCEL") && !s.point.empty() &&
      std::find(points.begin(), points.end(), s.point) == points.end())
    {
      points.push_back(s.point);
    }
  }

  Calibration cal;
  // One sensor's calibration (independent of the others: run side by side by `parallel`).
  auto calibrateSensor = [&](std::size_t ip) -> SensorCalibration
  {
    const std::string& point = points[ip];
    SensorCalibration sc;
    sc.point = point;
    const Signal* magn = find3(rec, point, "MAGN");
    const Signal* gyro = find3(rec, point, "GYRO");
    const Signal* accel = find3(rec, point, "ACCEL");

    if (options.magnetometer != MagnetometerMethod::None)
    {
      if (!magn)
      {
        sc.warnings.push_back(
          point + ": no 3-component " + point + "_MAGN signal; magnetometer not calibrated");
      }
      else
      {
        try
        {
          const auto samples = rowsOf(*magn, 0, N);
          sc.magn = options.magnetometer == MagnetometerMethod::MinMax
            ? fitMinMax(samples, options.magn)
            : fitEllipsoid(samples, options.magn);
          if (sc.magn.coverage < options.magn.minimumCoverage)
          {
            sc.warnings.push_back(point + ": the magnetometer calibration covers only " +
              num(100.0 * sc.magn.coverage, 3) + " % of the sphere (minimum " +
              num(100.0 * options.magn.minimumCoverage, 3) +
              " %); turn the sensor through all directions or the result cannot be trusted");
          }
        }
        catch (const CalibrationError& e)
        {
          sc.magn = MagnetometerCalibration();
          sc.warnings.push_back(point + ": magnetometer not calibrated: " + e.what());
        }
      }
    }

    if (needStill && gyro)
    {
      const double* a = accel ? accel->values.data() : nullptr;
      const StillDetection det =
        detectStill(gyro->values.data(), a, wBegin, wEnd, fs, options.still);
      if (options.gyroscope == GyroscopeMethod::TimeWindow)
      {
        // Refuse a window in which the sensor moved.
        std::size_t firstMoving = det.still.size();
        double maxG = 0.0, maxA = 0.0;
        for (std::size_t i = 0; i < det.still.size(); ++i)
        {
          if (!det.still[i] && firstMoving == det.still.size())
          {
            firstMoving = i;
          }
          if (std::isfinite(det.gyroMeanNorm[i]))
          {
            maxG = std::max(maxG, det.gyroMeanNorm[i]);
            maxA = std::max(maxA, det.accelNormStd[i]);
          }
        }
        if (firstMoving < det.still.size())
        {
          std::string why;
          if (!std::isfinite(det.gyroMeanNorm[firstMoving]))
          {
            why = "a sample is missing (NaN)";
          }
          else
          {
            why = "the mean gyroscope norm reaches " + num(maxG) + " rad/s (threshold " +
              num(options.still.gyroThreshold) + ") and the std of the accelerometer norm " +
              num(maxA) + " m/s^2 (threshold " + num(options.still.accelThreshold) + ")";
          }
          throw CalibrationError(point + ": the sensor moved in the gyroscope-bias time window [" +
            num(options.windowStart) + ", " + num(options.windowEnd) +
            "] s: from t = " + num(rec.time[wBegin + firstMoving], 6) + " s " + why);
        }
        GyroscopeCalibration g;
        g.method = GyroscopeMethod::TimeWindow;
        const auto w = rowsOf(*gyro, wBegin, wEnd);
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        for (const auto& v : w)
        {
          mean += v;
        }
        mean /= static_cast<double>(w.size());
        Eigen::Vector3d var = Eigen::Vector3d::Zero();
        for (const auto& v : w)
        {
          var += (v - mean).cwiseAbs2();
        }
        g.offset = mean;
        g.noiseStd =
          (var / static_cast<double>(std::max<std::size_t>(1, w.size() - 1))).cwiseSqrt();
        g.samples = w.size();
        g.windowStart = rec.time[wBegin];
        g.windowEnd = rec.time[wEnd - 1];
        sc.gyro = g;
      }
      else if (options.gyroscope == GyroscopeMethod::AutoStill)
      {
        if (det.segments.empty())
        {
          sc.warnings.push_back(point + ": gyroscope not calibrated: no still period of at least " +
            num(options.still.minimumDuration) + " s found (longest still run " +
            num(det.longestStill, 3) + " s); give a time window or relax the thresholds");
        }
        else
        {
          const auto seg = det.segments.front();
          const auto w = rowsOf(*gyro, wBegin + seg.first, wBegin + seg.second);
          Eigen::Vector3d mean = Eigen::Vector3d::Zero();
          for (const auto& v : w)
          {
            mean += v;
          }
          mean /= static_cast<double>(w.size());
          Eigen::Vector3d var = Eigen::Vector3d::Zero();
          for (const auto& v : w)
          {
            var += (v - mean).cwiseAbs2();
          }
          sc.gyro.method = GyroscopeMethod::AutoStill;
          sc.gyro.offset = mean;
          sc.gyro.noiseStd =
            (var / static_cast<double>(std::max<std::size_t>(1, w.size() - 1))).cwiseSqrt();
          sc.gyro.samples = w.size();
          sc.gyro.windowStart = rec.time[wBegin + seg.first];
          sc.gyro.windowEnd = rec.time[wBegin + seg.second - 1];
        }
      }
      if (options.accelerometer == AccelerometerMethod::MultiPosition)
      {
        if (!accel)
        {
          sc.warnings.push_back(
            point + ": no 3-component " + point + "_ACCEL signal; accelerometer not calibrated");
        }
        else
        {
          // Positions come from the whole recording (det covers only the
          // gyroscope window when one was given).
          const StillDetection all = options.gyroscope == GyroscopeMethod::TimeWindow
            ? detectStill(gyro->values.data(), accel->values.data(), 0, N, fs, options.still)
            : det;
          const std::size_t offset = options.gyroscope == GyroscopeMethod::TimeWindow ? 0 : wBegin;
          std::vector<Eigen::Vector3d> means;
          for (const auto& seg : all.segments)
          {
            Eigen::Vector3d mean = Eigen::Vector3d::Zero();
            for (std::size_t r = offset + seg.first; r < offset + seg.second; ++r)
            {
              mean += Eigen::Vector3d(accel->at(r, 0), accel->at(r, 1), accel->at(r, 2));
            }
            means.push_back(mean / static_cast<double>(seg.second - seg.first));
          }
          try
          {
            sc.accel = fitAccelerometer(means, options.gravity);
          }
          catch (const CalibrationError& e)
          {
            sc.warnings.push_back(point + ": accelerometer not calibrated: " + e.what());
          }
        }
      }
    }
    else if (needStill)
    {
      sc.warnings.push_back(point + ": no 3-component " + point +
        "_GYRO signal; gyroscope (and still detection for the accelerometer) not calibrated");
    }
    return sc;
  };
  // In batches of a few sensors, so that progress is reported (on the calling thread)
  // as it goes; the first failing sensor's error, as one after another would raise it.
  std::vector<SensorCalibration> results(points.size());
  std::vector<std::exception_ptr> errors(points.size());
  auto one = [&](std::size_t ip)
  {
    try
    {
      results[ip] = calibrateSensor(ip);
    }
    catch (...)
    {
      errors[ip] = std::current_exception();
    }
  };
  const std::size_t batch = parallel ? 4 : 1;
  for (std::size_t first = 0; first < points.size(); first += batch)
  {
    const std::size_t count = std::min(batch, points.size() - first);
    if (parallel)
    {
      parallel(count, [&](std::size_t k) { one(first + k); });
    }
    else
    {
      one(first);
    }
    for (std::size_t ip = first; ip < first + count; ++ip)
    {
      if (errors[ip])
      {
        std::rethrow_exception(errors[ip]);
      }
      cal.sensors.push_back(std::move(results[ip]));
    }
    if (progress)
    {
      progress(static_cast<double>(first + count) / static_cast<double>(points.size()));
    }
  }
  return cal;
}

std::vector<std::string> apply(const Calibration& calibration, SignalTable& table)
{
  std::vector<std::string> changed;
  const std::size_t N = table.rows();
  for (auto& s : table.signals)
  {
    if (s.components() != 3 || s.values.size() < 3 * N)
    {
      continue;
    }
    const SensorCalibration* c = calibration.find(s.point);
    if (!c)
    {
      continue;
    }
    Eigen::Matrix3d M = Eigen::Matrix3d::Identity();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    if (s.type == "MAGN" && c->magn.method != MagnetometerMethod::None)
    {
      M = c->magn.matrix;
      b = c->magn.offset;
    }
    else if (s.type == "GYRO" && c->gyro.method != GyroscopeMethod::None)
    {
      b = c->gyro.offset;
    }
    else if (s.type == "ACCEL" && c->accel.method != AccelerometerMethod::None)
    {
      M = c->accel.matrix;
      b = c->accel.offset;
    }
    else
    {
      continue;
    }
    for (std::size_t r = 0; r < N; ++r)
    {
      double* p = s.values.data() + 3 * r;
      const Eigen::Vector3d v = M * (Eigen::Vector3d(p[0], p[1], p[2]) - b);
      p[0] = v[0];
      p[1] = v[1];
      p[2] = v[2];
    }
    changed.push_back(s.name());
  }
  return changed;
}

std::size_t keepEarlier(Calibration& now, const Calibration& earlier)
{
  std::size_t kept = 0;
  for (auto& sensor : now.sensors)
  {
    const SensorCalibration* before = earlier.find(sensor.point);
    if (!before)
    {
      continue;
    }
    const auto drop = [&sensor](const std::string& what)
    {
      const std::string tag = sensor.point + ": " + what + " not calibrated";
      sensor.warnings.erase(std::remove_if(sensor.warnings.begin(), sensor.warnings.end(),
                              [&tag](const std::string& w) { return w.rfind(tag, 0) == 0; }),
        sensor.warnings.end());
    };
    if (sensor.gyro.method == GyroscopeMethod::None && before->gyro.method != GyroscopeMethod::None)
    {
      sensor.gyro = before->gyro;
      drop("gyroscope");
      ++kept;
    }
    if (sensor.magn.method == MagnetometerMethod::None &&
      before->magn.method != MagnetometerMethod::None)
    {
      sensor.magn = before->magn;
      drop("magnetometer");
      ++kept;
    }
  }
  return kept;
}

} // namespace calib

} // namespace imu
