// SPDX-License-Identifier: BSD-3-Clause
// The one data contract between pipeline stages, in plain C++ (no VTK).
//
// A SignalTable is a time column in seconds plus one Signal per tracked point
// and signal type, named "<point>_<TYPE>" with the Motion-BIDS type names:
//   ACCEL  3 comp. (x, y, z)      m/s^2, specific force in sensor axes
//   GYRO   3 comp. (x, y, z)      rad/s, in sensor axes
//   MAGN   3 comp. (x, y, z)      uT when known (else the file's unit), sensor axes
//   ORNT   4 comp. (w, x, y, z)   unit quaternion, sensor-to-earth, scalar first
//   POS    3 comp. (x, y, z)      m
//   JNTANG 1 or 3 comp.           degrees
// Any other Motion-BIDS type keeps its type name as suffix. The VTK layer maps
// a SignalTable one-to-one onto a vtkTable (see Common/vtkIMUTableConversion.h).
#ifndef imu_SignalTable_h
#define imu_SignalTable_h

#include <cstddef>
#include <deque>
#include <map>
#include <string>
#include <vector>

namespace imu
{

/// One multi-component signal of one tracked point, stored row-major:
/// values[row * components + c].
struct Signal
{
  std::string point;                       ///< tracked point, e.g. "upper_arm_left"
  std::string type;                        ///< Motion-BIDS type, e.g. "ACCEL"
  std::string unit;                        ///< unit of the stored values (contract unit, see above)
  std::vector<std::string> componentNames; ///< e.g. {"x","y","z"} or {"w","x","y","z"}
  std::vector<double> values;
  /// Values lent by another owner instead of copied (read-only, row-major like `values`):
  /// when set, `values` is empty and size(), data() and the const at() read these. The VTK
  /// adapters lend their input arrays this way (vtkIMUTableConversion::FromVTK with
  /// borrowing) to algorithms that only read them; the owner outlives the table.
  const double* borrowed = nullptr;
  std::size_t borrowedSize = 0;

  int components() const { return static_cast<int>(componentNames.size()); }
  std::string name() const { return point.empty() ? type : point + "_" + type; }
  /// Number of values (rows x components), owned or borrowed.
  std::size_t size() const { return borrowed ? borrowedSize : values.size(); }
  /// The values, owned or borrowed.
  const double* data() const { return borrowed ? borrowed : values.data(); }
  double& at(std::size_t row, int c) { return values[row * componentNames.size() + c]; }
  double at(std::size_t row, int c) const { return data()[row * componentNames.size() + c]; }
};

/// A table of signals sampled at common time stamps.
struct SignalTable
{
  std::vector<double> time; ///< seconds
  /// A deque, not a vector: the reference addSignal() returns stays valid when
  /// more signals are added (a vector's reallocation left it dangling; found by
  /// AddressSanitizer in a test that filled several signals after adding them).
  std::deque<Signal> signals;
  /// Sampling frequency in Hz (NaN when irregular / unknown).
  double samplingFrequency = 0.0;
  /// Free-form metadata that travels in field data (e.g. TrackingSystemName,
  /// Manufacturer, TaskName). Values are strings.
  std::map<std::string, std::string> metadata;
  /// Number of n/a (missing) samples per channel name, only channels with > 0.
  std::map<std::string, long long> missingPerChannel;

  std::size_t rows() const { return time.size(); }

  /// Adds a signal of the given components with rows() rows filled with value;
  /// the returned reference stays valid while the table lives.
  Signal& addSignal(const std::string& point, const std::string& type, const std::string& unit,
    const std::vector<std::string>& componentNames, double value = 0.0)
  {
    Signal s;
    s.point = point;
    s.type = type;
    s.unit = unit;
    s.componentNames = componentNames;
    s.values.assign(rows() * componentNames.size(), value);
    signals.push_back(std::move(s));
    return signals.back();
  }

  /// Finds a signal by full name ("<point>_<TYPE>"); nullptr if absent.
  const Signal* find(const std::string& name) const
  {
    for (const auto& s : signals)
    {
      if (s.name() == name)
      {
        return &s;
      }
    }
    return nullptr;
  }
  Signal* find(const std::string& name)
  {
    return const_cast<Signal*>(static_cast<const SignalTable*>(this)->find(name));
  }
};

/// Component names used by the contract for a type and number of components.
inline std::vector<std::string> contractComponents(const std::string& type, int n)
{
  if (type == "ORNT" && n == 4)
  {
    return { "w", "x", "y", "z" };
  }
  if (n == 3)
  {
    return { "x", "y", "z" };
  }
  if (n == 1)
  {
    return { "" };
  }
  std::vector<std::string> names;
  for (int i = 0; i < n; ++i)
  {
    names.push_back(std::to_string(i));
  }
  return names;
}

} // namespace imu

#endif
