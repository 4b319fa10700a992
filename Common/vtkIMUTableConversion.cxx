// SPDX-License-Identifier: BSD-3-Clause
#include "vtkIMUTableConversion.h"
#include "imu/base/LiveFields.h"

#include "imu/base/Error.h"
#include "imu/base/SignalTable.h"
#include "imu/base/LiveWindow.h"
#include "imu/base/TimeSeries.h"

#include "vtkDataSetAttributes.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkIdTypeArray.h"
#include "vtkInformation.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkStringArray.h"
#include "vtkTable.h"

#include <cctype>
#include <cmath>
#include <limits>
#include <map>

vtkStandardNewMacro(vtkIMUTableConversion);

namespace
{
const char* const kReservedFieldArrays[] = { "SamplingFrequency", "Units", "MissingSamplesChannel",
  "MissingSamplesCount" };

/// Adds `array` under `name` in constant time. vtkFieldData::AddArray looks
/// the array's name up among those already there (a table of 100k signals or
/// a sidecar of 100k keys took minutes); an array without a name is appended
/// at once, and the name is given after. Only for names known to be new (the
/// signals of one table, the keys of one map). `fd` has room (AllocateArrays).
void AppendNew(vtkFieldData* fd, vtkAbstractArray* array, const char* name)
{
  array->SetName(nullptr);
  fd->AddArray(array);
  array->SetName(name);
}

bool IsReserved(const std::string& name)
{
  for (const char* r : kReservedFieldArrays)
  {
    if (name == r)
    {
      return true;
    }
  }
  return false;
}
}

void vtkIMUTableConversion::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
}

std::string vtkIMUTableConversion::ContractUnit(const std::string& type)
{
  static const std::map<std::string, std::string> units = { { "ACCEL", "m/s^2" },
    { "GYRO", "rad/s" }, { "ANGACCEL", "rad/s^2" }, { "POS", "m" }, { "VEL", "m/s" },
    { "JNTANG", "deg" }, { "LATENCY", "s" }, { "ORNT", "n/a" } };
  auto it = units.find(type);
  return it == units.end() ? std::string() : it->second;
}

bool vtkIMUTableConversion::SplitName(
  const std::string& name, std::string& point, std::string& type)
{
  const auto pos = name.rfind('_');
  if (pos == std::string::npos || pos == 0 || pos + 1 >= name.size())
  {
    return false;
  }
  for (std::size_t i = pos + 1; i < name.size(); ++i)
  {
    const unsigned char c = static_cast<unsigned char>(name[i]);
    if (!(std::isupper(c) || std::isdigit(c)))
    {
      return false;
    }
  }
  point = name.substr(0, pos);
  type = name.substr(pos + 1);
  return true;
}

void vtkIMUTableConversion::AddFieldDoubles(
  vtkFieldData* fd, const std::string& name, const double* v, int n)
{
  vtkNew<vtkDoubleArray> a;
  a->SetName(name.c_str());
  a->SetNumberOfComponents(n);
  a->SetNumberOfTuples(1);
  for (int i = 0; i < n; ++i)
  {
    a->SetComponent(0, i, v[i]);
  }
  fd->AddArray(a);
}

std::string vtkIMUTableConversion::FieldString(vtkFieldData* fd, const char* name)
{
  auto* a = vtkStringArray::SafeDownCast(fd ? fd->GetAbstractArray(name) : nullptr);
  return a && a->GetNumberOfValues() > 0 ? a->GetValue(0) : std::string();
}

std::string vtkIMUTableConversion::ErrorMessage(const std::exception& e, const std::string& file)
{
  const std::string what = e.what();
  if (const auto* error = dynamic_cast<const imu::Error*>(&e))
  {
    if (!error->file().empty())
    {
      return what;
    }
  }
  if (file.empty() || what.rfind(file, 0) == 0)
  {
    return what;
  }
  return file + ": " + what;
}

void vtkIMUTableConversion::SetFieldString(
  vtkFieldData* fd, const std::string& name, const std::string& value)
{
  vtkNew<vtkStringArray> a;
  a->SetName(name.c_str());
  a->InsertNextValue(value);
  fd->AddArray(a);
}

bool vtkIMUTableConversion::IsIdleLiveTable(vtkTable* table)
{
  if (!table)
  {
    return false;
  }
  vtkFieldData* fd = table->GetFieldData();
  return imu::stream::isIdleLiveTable(FieldString(fd, imu::livefield::Stream),
    FieldString(fd, imu::livefield::SessionId), static_cast<std::size_t>(table->GetNumberOfRows()));
}

double vtkIMUTableConversion::GetSamplingFrequency(vtkFieldData* fd)
{
  if (fd)
  {
    if (auto* a = vtkDataArray::SafeDownCast(fd->GetAbstractArray("SamplingFrequency")))
    {
      if (a->GetNumberOfTuples() > 0)
      {
        return a->GetComponent(0, 0);
      }
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}

namespace
{
/// ToVTK of a table, freeing each signal's values after the copy when `release`.
void ToVTKColumns(const imu::SignalTable& in, imu::SignalTable* release, vtkTable* out)
{
  const vtkIdType rows = static_cast<vtkIdType>(in.rows());
  vtkNew<vtkDoubleArray> time;
  time->SetNumberOfTuples(rows);
  std::copy(in.time.begin(), in.time.end(), time->GetPointer(0));
  std::vector<vtkSmartPointer<vtkDoubleArray>> owned;
  std::vector<vtkDoubleArray*> columns;
  for (const auto& s : in.signals)
  {
    auto a = vtkSmartPointer<vtkDoubleArray>::New();
    a->SetNumberOfComponents(s.components());
    a->SetNumberOfTuples(rows);
    const std::size_t n =
      std::min(s.values.size(), static_cast<std::size_t>(rows) * s.components());
    std::copy(s.values.begin(), s.values.begin() + n, a->GetPointer(0));
    if (release)
    {
      std::vector<double>().swap(release->signals[owned.size()].values);
    }
    owned.push_back(a);
    columns.push_back(a);
  }
  vtkIMUTableConversion::ToVTK(in, time, columns, out);
}
}

void vtkIMUTableConversion::ToVTK(const imu::SignalTable& in, vtkTable* out)
{
  ToVTKColumns(in, nullptr, out);
}

void vtkIMUTableConversion::ToVTK(imu::SignalTable&& in, vtkTable* out)
{
  ToVTKColumns(in, &in, out);
}

void vtkIMUTableConversion::ToVTK(const imu::SignalTable& in, vtkDoubleArray* time,
  const std::vector<vtkDoubleArray*>& columns, vtkTable* out)
{
  out->Initialize();
  vtkFieldData* rowData = out->GetRowData();
  rowData->AllocateArrays(static_cast<int>(in.signals.size() + 1));
  AppendNew(rowData, time, TimeColumnName());

  vtkNew<vtkStringArray> units;
  units->SetNumberOfComponents(2);
  units->InsertNextValue(TimeColumnName());
  units->InsertNextValue("s");

  for (std::size_t k = 0; k < in.signals.size() && k < columns.size(); ++k)
  {
    const imu::Signal& s = in.signals[k];
    vtkDoubleArray* a = columns[k];
    for (int c = 0; c < s.components() && c < a->GetNumberOfComponents(); ++c)
    {
      if (!s.componentNames[c].empty())
      {
        a->SetComponentName(c, s.componentNames[c].c_str());
      }
    }
    AppendNew(rowData, a, s.name().c_str());
    units->InsertNextValue(s.name());
    units->InsertNextValue(s.unit);
  }

  vtkFieldData* fd = out->GetFieldData();
  fd->AllocateArrays(static_cast<int>(in.metadata.size() + 4));
  vtkNew<vtkDoubleArray> fs;
  fs->InsertNextValue(in.samplingFrequency);
  AppendNew(fd, fs, "SamplingFrequency");
  AppendNew(fd, units, "Units");
  for (const auto& kv : in.metadata)
  {
    if (IsReserved(kv.first))
    {
      continue;
    }
    vtkNew<vtkStringArray> m;
    m->InsertNextValue(kv.second);
    AppendNew(fd, m, kv.first.c_str());
  }
  vtkNew<vtkStringArray> missingNames;
  vtkNew<vtkIdTypeArray> missingCounts;
  for (const auto& kv : in.missingPerChannel)
  {
    missingNames->InsertNextValue(kv.first);
    missingCounts->InsertNextValue(static_cast<vtkIdType>(kv.second));
  }
  AppendNew(fd, missingNames, "MissingSamplesChannel");
  AppendNew(fd, missingCounts, "MissingSamplesCount");
}

bool vtkIMUTableConversion::FromVTK(vtkTable* in, imu::SignalTable& out, std::string& error)
{
  return FromVTKImpl(in, out, error, {}, false);
}

bool vtkIMUTableConversion::FromVTK(
  vtkTable* in, imu::SignalTable& out, std::string& error, const std::set<std::string>& types)
{
  return FromVTKImpl(in, out, error, types, false);
}

bool vtkIMUTableConversion::FromVTKBorrowed(
  vtkTable* in, imu::SignalTable& out, std::string& error, const std::set<std::string>& types)
{
  return FromVTKImpl(in, out, error, types, true);
}

bool vtkIMUTableConversion::FromVTKImpl(vtkTable* in, imu::SignalTable& out, std::string& error,
  const std::set<std::string>& types, bool borrow)
{
  out = imu::SignalTable();
  if (!in)
  {
    error = "no input table";
    return false;
  }
  auto* time = vtkDataArray::SafeDownCast(in->GetColumnByName(TimeColumnName()));
  if (!time || time->GetNumberOfComponents() != 1)
  {
    error = "the table has no 1-component 'time' column (seconds)";
    return false;
  }
  const vtkIdType rows = time->GetNumberOfTuples();
  out.time.resize(rows);
  for (vtkIdType i = 0; i < rows; ++i)
  {
    out.time[i] = time->GetComponent(i, 0);
  }

  vtkFieldData* fd = in->GetFieldData();
  std::map<std::string, std::string> unitOf;
  if (auto* units = vtkStringArray::SafeDownCast(fd ? fd->GetAbstractArray("Units") : nullptr))
  {
    if (units->GetNumberOfComponents() == 2)
    {
      for (vtkIdType t = 0; t < units->GetNumberOfTuples(); ++t)
      {
        unitOf[units->GetValue(2 * t)] = units->GetValue(2 * t + 1);
      }
    }
  }

  for (vtkIdType col = 0; col < in->GetNumberOfColumns(); ++col)
  {
    auto* a = vtkDataArray::SafeDownCast(in->GetColumn(col));
    if (!a || !a->GetName() || a == time)
    {
      continue;
    }
    imu::Signal s;
    const std::string name = a->GetName();
    if (!SplitName(name, s.point, s.type))
    {
      s.point.clear();
      s.type = name;
    }
    if (!types.empty() && types.count(s.type) == 0)
    {
      continue;
    }
    const int nc = a->GetNumberOfComponents();
    auto defaults = imu::contractComponents(s.type, nc);
    s.componentNames.resize(nc);
    for (int c = 0; c < nc; ++c)
    {
      const char* cn = a->GetComponentName(c);
      s.componentNames[c] = cn ? cn : defaults[c];
    }
    auto u = unitOf.find(name);
    s.unit = u != unitOf.end() ? u->second : ContractUnit(s.type);
    auto* d = vtkDoubleArray::SafeDownCast(a);
    if (borrow && d && d->GetNumberOfTuples() == rows)
    {
      s.borrowed = d->GetPointer(0);
      s.borrowedSize = static_cast<std::size_t>(rows) * nc;
      out.signals.push_back(std::move(s));
      continue;
    }
    s.values.resize(static_cast<std::size_t>(rows) * nc);
    if (d)
    {
      std::copy(d->GetPointer(0), d->GetPointer(0) + s.values.size(), s.values.begin());
    }
    else
    {
      for (vtkIdType i = 0; i < rows; ++i)
      {
        for (int c = 0; c < nc; ++c)
        {
          s.values[i * nc + c] = a->GetComponent(i, c);
        }
      }
    }
    out.signals.push_back(std::move(s));
  }

  out.samplingFrequency = GetSamplingFrequency(fd);
  if (fd)
  {
    for (int i = 0; i < fd->GetNumberOfArrays(); ++i)
    {
      auto* sa = vtkStringArray::SafeDownCast(fd->GetAbstractArray(i));
      if (sa && sa->GetName() && !IsReserved(sa->GetName()) && sa->GetNumberOfValues() == 1)
      {
        out.metadata[sa->GetName()] = sa->GetValue(0);
      }
    }
    auto* mn = vtkStringArray::SafeDownCast(fd->GetAbstractArray("MissingSamplesChannel"));
    auto* mc = vtkDataArray::SafeDownCast(fd->GetAbstractArray("MissingSamplesCount"));
    if (mn && mc && mn->GetNumberOfValues() == mc->GetNumberOfTuples())
    {
      for (vtkIdType i = 0; i < mn->GetNumberOfValues(); ++i)
      {
        out.missingPerChannel[mn->GetValue(i)] = static_cast<long long>(mc->GetComponent(i, 0));
      }
    }
  }
  return true;
}

void vtkIMUTableConversion::SetTimeInformation(
  vtkInformation* info, const double* times, vtkIdType n, vtkIdType maxSteps)
{
  if (!info || !times || n <= 0)
  {
    return;
  }
  const std::vector<double> t(times, times + n);
  const double range[2] = { t.front(), t.back() };
  info->Set(vtkStreamingDemandDrivenPipeline::TIME_RANGE(), range, 2);
  const std::vector<double> steps =
    imu::decimateTimes(t, static_cast<std::size_t>(std::max<vtkIdType>(maxSteps, 0)));
  if (!steps.empty())
  {
    info->Set(
      vtkStreamingDemandDrivenPipeline::TIME_STEPS(), steps.data(), static_cast<int>(steps.size()));
  }
}
