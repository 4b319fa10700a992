// SPDX-License-Identifier: BSD-3-Clause
// APDM Opal CSV exports (imu/io/APDM.h). Written by hand: no packaged library reads them.
#include "imu/io/APDM.h"

#include "imu/base/Error.h"
#include "imu/base/FileIO.h"
#include "imu/base/Text.h"
#include "imu/base/TrackedPoints.h"

#include <Eigen/Geometry>

#include <hdf5.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>

namespace imu
{
namespace apdm
{

namespace
{
const double kNaN = std::numeric_limits<double>::quiet_NaN();

[[noreturn]] void fail(
  const std::string& file, std::size_t line, std::size_t col, const std::string& msg)
{
  throw imu::Error::at(file, line, col, msg);
}

std::vector<std::string> cells(std::string_view line)
{
  std::vector<std::string> out;
  std::size_t b = 0;
  while (true)
  {
    const std::size_t e = line.find(',', b);
    std::string_view c = text::trim(line.substr(b, e == std::string_view::npos ? e : e - b));
    if (c.size() >= 2 && c.front() == '"' && c.back() == '"')
    {
      c = c.substr(1, c.size() - 2);
    }
    out.emplace_back(c);
    if (e == std::string_view::npos)
    {
      break;
    }
    b = e + 1;
  }
  return out;
}

bool parseNumber(std::string_view s, double& v)
{
  return text::parseCell(s, v);
}

std::string lower(std::string s)
{
  for (auto& c : s)
  {
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return s;
}

/// One column of the export.
struct Column
{
  std::string sensor, id, quantity, component, unit;
};

/// Quantity names of both layouts -> contract type ("" not read, "?" unknown).
std::string typeOf(const std::string& quantity)
{
  static const std::map<std::string, std::string> m = { { "Acceleration", "ACCEL" },
    { "Accelerometer", "ACCEL" }, { "Angular Velocity", "GYRO" }, { "Gyroscope", "GYRO" },
    { "Magnetic Field", "MAGN" }, { "Magnetometer", "MAGN" }, { "Orientation", "ORNT" },
    { "Temperature", "" }, { "Pressure", "" }, { "Barometer", "" } };
  const auto it = m.find(quantity);
  return it == m.end() ? "?" : it->second;
}

int componentOf(const std::string& type, const std::string& c)
{
  if (type == "ORNT")
  {
    return c == "S" || c == "Scalar" ? 0 : c == "X" ? 1 : c == "Y" ? 2 : c == "Z" ? 3 : -1;
  }
  return c == "X" ? 0 : c == "Y" ? 1 : c == "Z" ? 2 : -1;
}

/// The factor to the contract unit, 0 when the unit is not known.
double unitFactor(const std::string& type, const std::string& unit)
{
  if (unit.empty())
  {
    return 1.0; // format 7: APDM's SI
  }
  if (type == "ACCEL")
  {
    return unit == "m/s^2" || unit == "m/s/s" ? 1.0 : unit == "g" ? 9.80665 : 0.0;
  }
  if (type == "GYRO")
  {
    return unit == "rad/s" ? 1.0 : unit == "deg/s" ? M_PI / 180.0 : 0.0;
  }
  if (type == "MAGN")
  {
    return unit == "uT" || unit == "\xC2\xB5T" ? 1.0
      : unit == "mT"                           ? 1000.0
      : unit == "T"                            ? 1e6
                                               : 0.0;
  }
  return 1.0; // orientation: no unit
}
} // namespace

std::string apdmTrackedPoint(const std::string& label)
{
  static const std::map<std::string, std::string> m = { { "lumbar", "pelvis" },
    { "sacrum", "pelvis" }, { "pelvis", "pelvis" }, { "sternum", "sternum" },
    { "chest", "sternum" }, { "head", "head" }, { "right ankle", "lower_leg_right" },
    { "left ankle", "lower_leg_left" }, { "right shank", "lower_leg_right" },
    { "left shank", "lower_leg_left" }, { "right foot", "foot_right" },
    { "left foot", "foot_left" }, { "right thigh", "upper_leg_right" },
    { "left thigh", "upper_leg_left" }, { "right wrist", "forearm_right" },
    { "left wrist", "forearm_left" }, { "right upper arm", "upper_arm_right" },
    { "left upper arm", "upper_arm_left" }, { "right hand", "hand_right" },
    { "left hand", "hand_left" } };
  const auto it = m.find(lower(label));
  return it == m.end() ? std::string() : it->second;
}

namespace
{
bool hasSensorsGroup(const std::string& path);
}

bool isHdf5(const std::string& path)
{
  if (!io::isRegularFile(path))
  {
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  char sig[8] = { 0 };
  return in.read(sig, 8) && std::string(sig, 8) == std::string("\x89HDF\r\n\x1a\n", 8);
}

bool isExport(const std::string& path)
{
  if (!io::isRegularFile(path))
  {
    return false;
  }
  if (isHdf5(path))
  {
    return hasSensorsGroup(path); // an APDM recording, not any HDF5 file
  }
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::size_t n = 0;
  while (n++ < 8 && std::getline(in, line))
  {
    if (line.rfind("Format=", 0) == 0)
    {
      return true;
    }
    if (line.rfind("Time,", 0) == 0)
    {
      return line.find("/Acceleration/") != std::string::npos ||
        line.find("/Angular Velocity/") != std::string::npos ||
        line.find("/Orientation/") != std::string::npos;
    }
  }
  return false;
}

namespace
{
/// What both layouts (and the HDF5 file) share once their columns and values are read:
/// `columns[0]` and `values[0]` are the time (s, or microseconds when `micros`), `lineOf`
/// each sample's line (0 for a file without lines: an HDF5 dataset's row is named instead).
Trial assemble(const std::string& path, Trial trial, const std::vector<Column>& columns,
  std::vector<std::vector<double>>& values, const std::vector<std::size_t>& lineOf, bool format7,
  double rate, double fileRate, const ReadOptions& options, std::size_t first)
{
  auto failAt = [&](std::size_t i, const std::string& msg)
  {
    if (lineOf[i] == 0)
    {
      fail(path, 0, 0, msg + " (sample " + std::to_string(i) + ")");
    }
    fail(path, lineOf[i], 1, msg);
  };
  // Sensors and their signals.
  struct Slot
  {
    std::string type;
    int comp = -1;
    double factor = 1.0;
  };
  std::vector<Slot> slots(columns.size());
  std::vector<std::string> sensorOrder;
  std::map<std::string, std::string> idOf;
  std::set<std::string> notRead;
  for (std::size_t c = 1; c < columns.size(); ++c)
  {
    const Column& col = columns[c];
    const std::string type = col.sensor.empty() ? "?" : typeOf(col.quantity);
    if (type == "?")
    {
      if (!(col.quantity.empty() && col.component.empty() && col.sensor.empty()))
      {
        trial.unknownColumns.push_back((col.sensor.empty() ? "" : col.sensor + "/") + col.quantity +
          (col.component.empty() ? "" : "/" + col.component));
      }
      continue;
    }
    if (type.empty())
    {
      notRead.insert(col.quantity);
      continue;
    }
    const int comp = componentOf(type, col.component);
    if (comp < 0)
    {
      trial.unknownColumns.push_back(col.sensor + "/" + col.quantity + "/" + col.component);
      continue;
    }
    const double f = unitFactor(type, col.unit);
    if (f == 0.0)
    {
      fail(path, first, c + 1,
        "the unit '" + text::printable(col.unit) + "' of " + col.sensor + "/" + col.quantity +
          " is not known");
    }
    slots[c] = { type, comp, f };
    if (std::find(sensorOrder.begin(), sensorOrder.end(), col.sensor) == sensorOrder.end())
    {
      sensorOrder.push_back(col.sensor);
      idOf[col.sensor] = col.id;
    }
  }
  if (sensorOrder.empty())
  {
    fail(path, first, 0, "no accelerometer, gyroscope, magnetometer or orientation columns");
  }
  for (const auto& q : notRead)
  {
    trial.notes.push_back(q + " not read");
  }
  const std::size_t n = lineOf.size();
  if (n == 0)
  {
    fail(path, 0, 0, "no samples");
  }
  std::vector<double> t = values[0];
  const double t0 = t[0];
  for (auto& v : t)
  {
    v = format7 ? (v - t0) * 1e-6 : v; // microseconds since 1970 -> s from the start
  }
  for (std::size_t i = 1; i < n; ++i)
  {
    if (!(t[i] > t[i - 1]))
    {
      failAt(i, "the time does not increase");
    }
  }
  std::string how = "given";
  if (!(rate > 0.0))
  {
    rate = fileRate;
    how = "the file's Sample Rate";
  }
  if (!(rate > 0.0))
  {
    if (n < 2)
    {
      fail(path, 0, 0, "one sample and no Sample Rate: give the rate");
    }
    std::vector<double> d;
    for (std::size_t i = 1; i < n; ++i)
    {
      d.push_back(t[i] - t[i - 1]);
    }
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    rate = 1.0 / d[d.size() / 2];
    // refined over the whole span (the times are rounded to microseconds)
    const double span = t[n - 1] - t[0];
    const double steps = std::round(span * rate);
    if (steps > 0)
    {
      rate = steps / span;
    }
    how = "the time steps";
  }
  trial.notes.push_back(text::number(rate, 6) + " Hz (" + how + ")");
  // Each sample on the grid t_first + k / rate; a gap becomes NaN rows.
  std::vector<long long> index(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    const double k = (t[i] - t[0]) * rate;
    index[i] = std::llround(k);
    if (std::abs(k - double(index[i])) > 0.25 || (i && index[i] == index[i - 1]))
    {
      failAt(i,
        "the time " + text::shortest(values[0][i]) + " is not on the " + text::number(rate, 6) +
          " Hz sample grid");
    }
  }
  const std::size_t rows = static_cast<std::size_t>(index.back() + 1);
  if (rows > 20 * n + 1000)
  {
    failAt(lineOf.size() - 1, "the time jumps far beyond the samples (a wrong rate?)");
  }
  if (rows != n)
  {
    trial.notes.push_back(std::to_string(rows - n) + " samples missing (NaN rows)");
  }
  SignalTable& table = trial.table;
  table.time.resize(rows);
  const double start = format7 ? 0.0 : t[0];
  for (std::size_t r = 0; r < rows; ++r)
  {
    table.time[r] = start + double(r) / rate;
  }
  table.samplingFrequency = rate;
  table.metadata["SamplingFrequency"] = text::shortest(rate);
  table.metadata["Manufacturer"] = "APDM";
  if (format7)
  {
    table.metadata["APDMStartTime"] = text::shortest(t0 * 1e-6) + " s since 1970-01-01 (UTC)";
  }
  // Tracked points.
  std::map<std::string, std::string> pointOf;
  std::set<std::string> usedPoints;
  for (const auto& [key, point] : options.mapping.points)
  {
    bool found = false;
    for (const auto& s : sensorOrder)
    {
      found = found || s == key || idOf[s] == key;
    }
    if (!found)
    {
      std::string list;
      for (const auto& s : sensorOrder)
      {
        list += (list.empty() ? "" : ", ") + s + (idOf[s] != s ? " (" + idOf[s] + ")" : "");
      }
      const auto line = options.mapping.lines.find(key);
      fail(options.mapping.source.empty() ? std::string("the mapping") : options.mapping.source,
        line != options.mapping.lines.end() ? line->second : 0, 0,
        "sensor " + key + " (" + point + ") is not in " + path + " (its sensors: " + list + ")");
    }
  }
  std::string devices;
  for (const auto& s : sensorOrder)
  {
    std::string p;
    for (const auto& [key, point] : options.mapping.points)
    {
      if (key == s || key == idOf[s])
      {
        p = point;
      }
    }
    if (p.empty())
    {
      p = apdmTrackedPoint(s);
    }
    if (p.empty())
    {
      p = lower(s);
      std::replace(p.begin(), p.end(), ' ', '_');
    }
    if (!usedPoints.insert(p).second)
    {
      fail(path, first, 0, "two sensors become the tracked point '" + p + "' (give a mapping)");
    }
    pointOf[s] = p;
    devices +=
      (devices.empty() ? "" : "; ") + s + (idOf[s] != s ? " (" + idOf[s] + ")" : "") + "=" + p;
  }
  table.metadata["APDMSensors"] = devices;
  // Signals.
  std::map<std::pair<std::string, std::string>, Signal*> sig;
  for (const auto& s : sensorOrder)
  {
    for (const char* type : { "ACCEL", "GYRO", "MAGN", "ORNT" })
    {
      bool has = false;
      for (std::size_t c = 1; c < columns.size(); ++c)
      {
        has = has || (columns[c].sensor == s && slots[c].type == type);
      }
      if (!has)
      {
        continue;
      }
      const std::string t2 = type;
      Signal& g = t2 == "ORNT"
        ? table.addSignal(pointOf[s], t2, "n/a", { "w", "x", "y", "z" }, kNaN)
        : t2 == "ACCEL" ? table.addSignal(pointOf[s], t2, "m/s^2", { "x", "y", "z" }, kNaN)
        : t2 == "GYRO"  ? table.addSignal(pointOf[s], t2, "rad/s", { "x", "y", "z" }, kNaN)
                        : table.addSignal(pointOf[s], t2, "uT", { "x", "y", "z" }, kNaN);
      sig[{ s, t2 }] = &g;
    }
  }
  for (std::size_t c = 1; c < columns.size(); ++c)
  {
    if (slots[c].comp < 0)
    {
      continue;
    }
    Signal* g = sig[{ columns[c].sensor, slots[c].type }];
    for (std::size_t i = 0; i < n; ++i)
    {
      g->at(static_cast<std::size_t>(index[i]), slots[c].comp) = values[c][i] * slots[c].factor;
    }
  }
  // Orientation: APDM's earth frame (x magnetic north, y west, z up) -> ENU.
  Eigen::Matrix3d C;
  C << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  const Eigen::Quaterniond toENU(C);
  for (const auto& s : sensorOrder)
  {
    auto it = sig.find({ s, "ORNT" });
    if (it == sig.end())
    {
      continue;
    }
    Signal& o = *it->second;
    for (std::size_t r = 0; r < rows; ++r)
    {
      Eigen::Quaterniond q(o.at(r, 0), o.at(r, 1), o.at(r, 2), o.at(r, 3));
      if (!q.coeffs().allFinite())
      {
        for (int c = 0; c < 4; ++c)
        {
          o.at(r, c) = kNaN; // a quaternion with a missing component is missing
        }
        continue;
      }
      if (std::abs(q.norm() - 1.0) > 0.01)
      {
        fail(path, 0, 0,
          s + "/Orientation at " + text::shortest(table.time[r]) +
            " s is not a unit quaternion (norm " + text::number(q.norm(), 6) + ")");
      }
      q = toENU * q.normalized();
      if (q.w() < 0)
      {
        q.coeffs() = -q.coeffs();
      }
      o.at(r, 0) = q.w();
      o.at(r, 1) = q.x();
      o.at(r, 2) = q.y();
      o.at(r, 3) = q.z();
    }
  }
  std::string notes;
  for (const auto& x : trial.notes)
  {
    notes += (notes.empty() ? "" : "; ") + x;
  }
  table.metadata["APDMNotes"] = notes;
  return trial;
}
} // namespace

// ---------------------------------------------------------------------------
// APDM's native HDF5 (.h5), read with the HDF5 library (Debian's libhdf5). The layout, as
// APDM documents it and public readers use it (scikit-digital-health's ReadApdmH5, APDM's
// own Matlab examples): /Sensors/<case id>/Accelerometer, Gyroscope, Magnetometer (N x 3,
// m/s^2, rad/s, uT), /Sensors/<id>/Time (N, microseconds since 1970), the sensor's label in
// the attribute "Label 0" of /Sensors/<id>/Configuration, and the orientation estimate in
// /Processed/<id>/Orientation (N x 4, scalar first, APDM's north-west-up earth).
namespace
{
/// An HDF5 identifier closed by its own close function.
struct H5Id
{
  hid_t id = -1;
  herr_t (*close)(hid_t) = nullptr;
  H5Id(hid_t i, herr_t (*c)(hid_t))
    : id(i)
    , close(c)
  {
  }
  ~H5Id()
  {
    if (this->id >= 0 && this->close)
    {
      this->close(this->id);
    }
  }
  H5Id(const H5Id&) = delete;
  H5Id& operator=(const H5Id&) = delete;
  bool ok() const { return this->id >= 0; }
};

/// HDF5's own error printing off while reading (an untrusted file makes it chatty).
struct QuietHdf5
{
  H5E_auto2_t func = nullptr;
  void* data = nullptr;
  QuietHdf5()
  {
    H5Eget_auto2(H5E_DEFAULT, &this->func, &this->data);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, this->func, this->data); }
};

bool linkExists(hid_t loc, const std::string& name)
{
  return H5Lexists(loc, name.c_str(), H5P_DEFAULT) > 0;
}

/// A dataset of `cols` columns (1: a vector) as rows x cols doubles; false with `why`.
bool readMatrix(hid_t loc, const std::string& name, std::size_t cols, std::vector<double>& out,
  std::size_t& rows, std::string& why)
{
  H5Id ds(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!ds.ok())
  {
    why = "cannot open the dataset";
    return false;
  }
  H5Id space(H5Dget_space(ds.id), H5Sclose);
  const int rank = space.ok() ? H5Sget_simple_extent_ndims(space.id) : -1;
  hsize_t dims[2] = { 0, 0 };
  if (rank < 1 || rank > 2 || H5Sget_simple_extent_dims(space.id, dims, nullptr) < 0)
  {
    why = "not a 1- or 2-dimensional dataset";
    return false;
  }
  const hsize_t c = rank == 2 ? dims[1] : 1;
  if (c != cols)
  {
    why = "has " + std::to_string(c) + " columns, " + std::to_string(cols) + " expected";
    return false;
  }
  if (dims[0] > (hsize_t(1) << 31) / cols)
  {
    why = "is too large";
    return false;
  }
  rows = static_cast<std::size_t>(dims[0]);
  out.assign(rows * cols, kNaN);
  H5Id type(H5Dget_type(ds.id), H5Tclose);
  const H5T_class_t cls = type.ok() ? H5Tget_class(type.id) : H5T_NO_CLASS;
  if (cls != H5T_FLOAT && cls != H5T_INTEGER)
  {
    why = "is not numeric";
    return false;
  }
  if (rows > 0 && H5Dread(ds.id, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
  {
    why = "cannot be read";
    return false;
  }
  return true;
}

/// The Time dataset exactly (microseconds, 64-bit integers).
bool readTimes(hid_t loc, std::vector<std::uint64_t>& out, std::string& why)
{
  H5Id ds(H5Dopen2(loc, "Time", H5P_DEFAULT), H5Dclose);
  if (!ds.ok())
  {
    why = "no Time dataset";
    return false;
  }
  H5Id space(H5Dget_space(ds.id), H5Sclose);
  const hssize_t n = space.ok() ? H5Sget_simple_extent_npoints(space.id) : -1;
  if (n < 0 || n > (hssize_t(1) << 31))
  {
    why = "Time: not a readable dataset";
    return false;
  }
  out.assign(static_cast<std::size_t>(n), 0);
  if (n > 0 && H5Dread(ds.id, H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
  {
    why = "Time cannot be read as integers";
    return false;
  }
  return true;
}

/// A string attribute (fixed or variable length); "" when there is none.
std::string stringAttribute(hid_t loc, const std::string& object, const char* name)
{
  if (!linkExists(loc, object) || H5Aexists_by_name(loc, object.c_str(), name, H5P_DEFAULT) <= 0)
  {
    return {};
  }
  H5Id a(H5Aopen_by_name(loc, object.c_str(), name, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!a.ok())
  {
    return {};
  }
  H5Id type(H5Aget_type(a.id), H5Tclose);
  if (!type.ok() || H5Tget_class(type.id) != H5T_STRING)
  {
    return {};
  }
  H5Id space(H5Aget_space(a.id), H5Sclose);
  if (!space.ok() || H5Sget_simple_extent_npoints(space.id) != 1)
  {
    return {};
  }
  std::string out;
  if (H5Tis_variable_str(type.id) > 0)
  {
    H5Id mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem.id, H5T_VARIABLE);
    char* p = nullptr;
    if (H5Aread(a.id, mem.id, &p) >= 0 && p)
    {
      out = p;
      H5free_memory(p);
    }
  }
  else
  {
    const std::size_t size = H5Tget_size(type.id);
    if (size > 0 && size < 4096)
    {
      // one byte more than stored: a string that fills its size has no terminator in the
      // file (NULLPAD), and a NULLTERM memory type of the same size would drop its last byte
      std::string buf(size + 1, '\0');
      H5Id mem(H5Tcopy(H5T_C_S1), H5Tclose);
      H5Tset_size(mem.id, size + 1);
      if (H5Aread(a.id, mem.id, &buf[0]) >= 0)
      {
        out = buf.substr(0, buf.find('\0'));
      }
    }
  }
  return std::string(text::trim(out));
}
bool hasSensorsGroup(const std::string& path)
{
  QuietHdf5 quiet;
  H5Id file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  return file.ok() && linkExists(file.id, "Sensors");
}
} // namespace

Trial readH5(const std::string& path, const ReadOptions& options)
{
  if (!io::isRegularFile(path))
  {
    fail(path, 0, 0, "not a regular file");
  }
  QuietHdf5 quiet;
  H5Id file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.ok())
  {
    fail(path, 0, 0, "not a readable HDF5 file");
  }
  if (!linkExists(file.id, "Sensors"))
  {
    fail(path, 0, 0, "no /Sensors group: not an APDM recording");
  }
  H5Id sensors(H5Gopen2(file.id, "Sensors", H5P_DEFAULT), H5Gclose);
  H5G_info_t info;
  if (!sensors.ok() || H5Gget_info(sensors.id, &info) < 0)
  {
    fail(path, 0, 0, "/Sensors is not a group");
  }
  std::vector<std::string> ids;
  for (hsize_t i = 0; i < info.nlinks && i < 1024; ++i)
  {
    char name[256] = { 0 };
    if (H5Lget_name_by_idx(
          sensors.id, ".", H5_INDEX_NAME, H5_ITER_INC, i, name, sizeof(name), H5P_DEFAULT) > 0)
    {
      ids.emplace_back(name);
    }
  }
  if (ids.empty())
  {
    fail(path, 0, 0, "/Sensors has no sensors");
  }
  Trial trial;
  trial.notes.push_back("APDM HDF5");
  std::vector<Column> columns(1);
  columns[0].quantity = "Time";
  std::vector<std::vector<double>> values(1);
  std::vector<std::uint64_t> times;
  std::string timesOf;
  const bool processed = linkExists(file.id, "Processed");
  for (const auto& id : ids)
  {
    const std::string where = "/Sensors/" + id;
    H5Id g(H5Gopen2(sensors.id, id.c_str(), H5P_DEFAULT), H5Gclose);
    if (!g.ok())
    {
      fail(path, 0, 0, where + " is not a group");
    }
    std::vector<std::uint64_t> t;
    std::string why;
    if (!readTimes(g.id, t, why))
    {
      fail(path, 0, 0, where + ": " + why);
    }
    if (timesOf.empty())
    {
      times = t;
      timesOf = where;
    }
    else if (t != times)
    {
      fail(path, 0, 0,
        where + "/Time differs from " + timesOf + "/Time (" + std::to_string(t.size()) + " and " +
          std::to_string(times.size()) + " samples): the sensors were not recorded together");
    }
    std::string label = stringAttribute(g.id, "Configuration", "Label 0");
    if (label.empty())
    {
      label = id;
    }
    auto add = [&](hid_t loc, const std::string& dataset, const char* quantity, std::size_t cols,
                 const std::string& at)
    {
      if (!linkExists(loc, dataset))
      {
        return;
      }
      std::vector<double> m;
      std::size_t rows = 0;
      std::string w;
      if (!readMatrix(loc, dataset, cols, m, rows, w))
      {
        fail(path, 0, 0, at + "/" + dataset + " " + w);
      }
      if (rows != times.size())
      {
        fail(path, 0, 0,
          at + "/" + dataset + " has " + std::to_string(rows) + " rows, Time " +
            std::to_string(times.size()));
      }
      static const char* xyz[] = { "X", "Y", "Z" };
      static const char* sxyz[] = { "S", "X", "Y", "Z" };
      for (std::size_t c = 0; c < cols; ++c)
      {
        columns.push_back({ label, id, quantity, cols == 4 ? sxyz[c] : xyz[c], "" });
        std::vector<double> v(rows);
        for (std::size_t r = 0; r < rows; ++r)
        {
          v[r] = m[r * cols + c];
        }
        values.push_back(std::move(v));
      }
    };
    add(g.id, "Accelerometer", "Accelerometer", 3, where);
    add(g.id, "Gyroscope", "Gyroscope", 3, where);
    add(g.id, "Magnetometer", "Magnetometer", 3, where);
    if (processed && linkExists(file.id, "Processed/" + id))
    {
      H5Id pg(H5Gopen2(file.id, ("Processed/" + id).c_str(), H5P_DEFAULT), H5Gclose);
      if (pg.ok())
      {
        add(pg.id, "Orientation", "Orientation", 4, "/Processed/" + id);
      }
    }
  }
  // the time as microseconds from the first sample (exact in double below 2^53 us)
  values[0].resize(times.size());
  for (std::size_t i = 0; i < times.size(); ++i)
  {
    values[0][i] = static_cast<double>(times[i]);
  }
  if (times.empty())
  {
    fail(path, 0, 0, "no samples");
  }
  const std::vector<std::size_t> lineOf(times.size(), 0);
  return assemble(
    path, std::move(trial), columns, values, lineOf, true, options.samplingRate, 0.0, options, 0);
}

Trial read(const std::string& path, const ReadOptions& options)
{
  if (isHdf5(path))
  {
    return readH5(path, options);
  }
  std::string text;
  try
  {
    text = io::readRegularFile(path, 4ull << 30);
  }
  catch (const std::exception& e)
  {
    fail(path, 0, 0, e.what());
  }
  std::vector<std::string_view> lines;
  for (std::size_t at = 0; at < text.size();)
  {
    std::size_t end = text.find('\n', at);
    if (end == std::string::npos)
    {
      end = text.size();
    }
    std::string_view l(text.data() + at, end - at);
    if (!l.empty() && l.back() == '\r')
    {
      l.remove_suffix(1);
    }
    lines.push_back(l);
    at = end + 1;
  }
  Trial trial;
  std::vector<Column> columns; // columns[0] is the time
  std::size_t first = 0;       // the first data line (0-based)
  bool format7 = false;
  double rate = options.samplingRate, fileRate = 0.0;
  if (!lines.empty() && lines[0].rfind("Format=", 0) == 0)
  {
    format7 = true;
    const auto ids = cells(lines[0]);
    if (ids[0] != "Format=7")
    {
      fail(path, 1, 1, "'" + text::printable(ids[0]) + "': only APDM's CSV Format=7 is known");
    }
    if (lines.size() < 3)
    {
      fail(path, lines.size(), 0, "the three header lines of Format=7 are not all there");
    }
    const auto quantities = cells(lines[1]);
    const auto comps = cells(lines[2]);
    if (quantities[0] != "Time")
    {
      fail(path, 2, 1, "the quantity line does not start with Time");
    }
    columns.resize(std::max(quantities.size(), comps.size()));
    columns[0].quantity = "Time";
    std::string sensor, id, quantity;
    for (std::size_t c = 1; c < columns.size(); ++c)
    {
      if (c < ids.size() && !ids[c].empty())
      {
        id = ids[c];
        sensor = c + 3 < ids.size() && !ids[c + 3].empty() ? ids[c + 3] : ids[c];
        quantity.clear();
      }
      if (id.empty())
      {
        fail(path, 1, c + 1, "a column before the first sensor id");
      }
      if (c < quantities.size() && !quantities[c].empty())
      {
        quantity = quantities[c];
      }
      columns[c] = { sensor, id, quantity, c < comps.size() ? comps[c] : "", "" };
    }
    first = 3;
    trial.notes.push_back("APDM CSV Format=7");
  }
  else
  {
    std::size_t l = 0;
    for (; l < lines.size(); ++l)
    {
      const auto c = cells(lines[l]);
      if (c[0] == "Time")
      {
        break;
      }
      if (c[0] == "Sample Rate:")
      {
        if (c.size() < 2 || !parseNumber(c[1], fileRate) || !(fileRate > 0.0) ||
          !std::isfinite(fileRate))
        {
          fail(path, l + 1, 2, "the sample rate is not a number of Hz");
        }
      }
      else if (c[0] == "Test Name:" && c.size() > 1)
      {
        trial.table.metadata["TaskDescription"] = c[1];
      }
      else if (c[0].empty() || c[0].back() != ':')
      {
        fail(path, l + 1, 1,
          "not an APDM export: no 'Format=7' line and no 'Time,<sensor>/<quantity>/<axis>' column "
          "line");
      }
    }
    if (l == lines.size())
    {
      fail(path, 0, 0, "no 'Time,...' column line: not an APDM export");
    }
    const auto names = cells(lines[l]);
    std::vector<std::string> units;
    if (l + 1 < lines.size() && cells(lines[l + 1])[0] == "s")
    {
      units = cells(lines[l + 1]);
      first = l + 2;
    }
    else
    {
      first = l + 1;
    }
    columns.resize(names.size());
    columns[0].quantity = "Time";
    for (std::size_t c = 1; c < names.size(); ++c)
    {
      const std::string& n = names[c];
      const auto a = n.find('/');
      const auto b = a == std::string::npos ? a : n.find('/', a + 1);
      if (b == std::string::npos || n.find('/', b + 1) != std::string::npos)
      {
        columns[c] = { "", "", n, "", "" }; // listed as unknown below
        continue;
      }
      columns[c] = { n.substr(0, a), n.substr(0, a), n.substr(a + 1, b - a - 1), n.substr(b + 1),
        c < units.size() ? units[c] : "" };
    }
    trial.notes.push_back("APDM CSV with sensor/quantity/axis columns");
  }
  // The samples.
  std::vector<std::vector<double>> values(columns.size());
  std::vector<std::size_t> lineOf;
  for (std::size_t l = first; l < lines.size(); ++l)
  {
    if (text::trim(lines[l]).empty())
    {
      continue;
    }
    auto c = cells(lines[l]);
    while (c.size() > columns.size() && c.back().empty())
    {
      c.pop_back();
    }
    if (c.size() != columns.size())
    {
      fail(path, l + 1, 0,
        std::to_string(c.size()) + " fields, the header has " + std::to_string(columns.size()));
    }
    for (std::size_t k = 0; k < c.size(); ++k)
    {
      double v = 0;
      if (!parseNumber(c[k], v))
      {
        fail(path, l + 1, k + 1, "'" + text::printable(c[k]) + "' is not a number");
      }
      values[k].push_back(v);
    }
    if (!std::isfinite(values[0].back()))
    {
      fail(path, l + 1, 1, "no time");
    }
    lineOf.push_back(l + 1);
  }
  return assemble(
    path, std::move(trial), columns, values, lineOf, format7, rate, fileRate, options, first);
}

} // namespace apdm
} // namespace imu
