// SPDX-License-Identifier: BSD-3-Clause
#include "vtkIMUPointsFromTable.h"

#include "vtkIMUTableConversion.h"

#include "imu/base/TimeSeries.h"

#include "vtkCellArray.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkStringArray.h"
#include "vtkTable.h"
#include "vtkUnsignedCharArray.h"

#include <cmath>
#include <map>
#include <sstream>
#include <utility>

vtkStandardNewMacro(vtkIMUPointsFromTable);

namespace
{
std::string Trim(const std::string& s)
{
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string::npos)
  {
    return std::string();
  }
  const auto last = s.find_last_not_of(" \t\r\n");
  return s.substr(first, last - first + 1);
}

/// Splits "a:b, c:d" into pairs; entries that are not exactly two non-empty
/// names joined by one colon go to `malformed` (as written).
std::vector<std::pair<std::string, std::string>> ParseSegments(
  const std::string& text, std::vector<std::string>& malformed)
{
  std::vector<std::pair<std::string, std::string>> pairs;
  std::size_t start = 0;
  while (start <= text.size())
  {
    std::size_t end = text.find(',', start);
    if (end == std::string::npos)
    {
      end = text.size();
    }
    const std::string entry = Trim(text.substr(start, end - start));
    if (!entry.empty())
    {
      const auto colon = entry.find(':');
      const std::string a = colon == std::string::npos ? "" : Trim(entry.substr(0, colon));
      const std::string b = colon == std::string::npos ? "" : Trim(entry.substr(colon + 1));
      if (a.empty() || b.empty() || b.find(':') != std::string::npos)
      {
        malformed.push_back(entry);
      }
      else
      {
        pairs.emplace_back(a, b);
      }
    }
    start = end + 1;
  }
  return pairs;
}
}

vtkIMUPointsFromTable::vtkIMUPointsFromTable() = default;
vtkIMUPointsFromTable::~vtkIMUPointsFromTable() = default;

void vtkIMUPointsFromTable::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Segments: \"" << this->Segments << "\"\n";
  os << indent << "PointSuffix: \"" << this->PointSuffix << "\"\n";
  os << indent << "MaximumTimeSteps: " << this->MaximumTimeSteps << "\n";
}

int vtkIMUPointsFromTable::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkTable");
  return 1;
}

void vtkIMUPointsFromTable::WarnOnce(const std::string& message, std::string& last)
{
  if (!message.empty() && message != last)
  {
    vtkWarningMacro(<< message);
  }
  last = message;
}

std::string vtkIMUPointsFromTable::UpdateTimeCache(vtkTable* table)
{
  auto* time = table
    ? vtkDataArray::SafeDownCast(table->GetColumnByName(vtkIMUTableConversion::TimeColumnName()))
    : nullptr;
  if (!time || time->GetNumberOfComponents() != 1)
  {
    this->TimeCache.clear();
    this->TimeCacheArray = nullptr;
    return "the input table has no numeric 1-component 'time' column (seconds)";
  }
  if (time != this->TimeCacheArray || time->GetMTime() != this->TimeCacheMTime)
  {
    const vtkIdType n = time->GetNumberOfTuples();
    this->TimeCache.resize(static_cast<std::size_t>(n));
    for (vtkIdType i = 0; i < n; ++i)
    {
      this->TimeCache[static_cast<std::size_t>(i)] = time->GetComponent(i, 0);
    }
    this->TimeCacheArray = time;
    this->TimeCacheMTime = time->GetMTime();
  }
  const std::string problem = imu::checkTimeColumn(this->TimeCache);
  return problem.empty() ? problem : "column 'time': " + problem;
}

int vtkIMUPointsFromTable::RequestInformation(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  outInfo->Remove(vtkStreamingDemandDrivenPipeline::TIME_STEPS());
  outInfo->Remove(vtkStreamingDemandDrivenPipeline::TIME_RANGE());

  // Time lives in the data (the time column), not in the upstream pipeline
  // information, so the input is brought up to date here. The table does not
  // depend on the requested time (see RequestUpdateExtent), so this is the
  // same execution RequestData will use.
  int producerPort = 0;
  vtkAlgorithm* producer = this->GetInputAlgorithm(0, 0, producerPort);
  if (producer)
  {
    producer->Update(producerPort);
  }
  vtkTable* table = vtkTable::GetData(inputVector[0]->GetInformationObject(0));
  if (!table || !this->UpdateTimeCache(table).empty() || this->TimeCache.empty())
  {
    return 1; // nothing to advertise; RequestData reports the problem
  }
  vtkIMUTableConversion::SetTimeInformation(outInfo, this->TimeCache.data(),
    static_cast<vtkIdType>(this->TimeCache.size()), this->MaximumTimeSteps);
  return 1;
}

int vtkIMUPointsFromTable::RequestUpdateExtent(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector*)
{
  // The whole table serves every time: do not ask upstream for a time step
  // (a time-independent reader would otherwise re-execute on every change).
  vtkInformation* inInfo = inputVector[0]->GetInformationObject(0);
  if (inInfo)
  {
    inInfo->Remove(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP());
  }
  return 1;
}

int vtkIMUPointsFromTable::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkTable* table = vtkTable::GetData(inputVector[0]->GetInformationObject(0));
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  vtkPolyData* output = vtkPolyData::GetData(outInfo);
  if (!table || !output)
  {
    vtkErrorMacro(<< "missing input table or output poly data");
    return 0;
  }
  if (vtkIMUTableConversion::IsIdleLiveTable(table))
  {
    output->Initialize(); // a station without a session: no points yet
    return 1;
  }
  const std::string timeProblem = this->UpdateTimeCache(table);
  if (!timeProblem.empty())
  {
    vtkErrorMacro(<< timeProblem);
    return 0;
  }
  const std::vector<double>& t = this->TimeCache;
  const std::size_t rows = t.size();

  double when = rows ? t.front() : 0.0;
  if (outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP()))
  {
    when = outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP());
  }
  const imu::Bracket at = rows ? imu::bracket(t, when) : imu::Bracket();

  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkStringArray> names;
  names->SetName("name");
  vtkNew<vtkUnsignedCharArray> valid;
  valid->SetName("valid");
  vtkNew<vtkCellArray> verts;
  std::map<std::string, vtkIdType> idOf;
  std::vector<bool> isValid;

  const std::string& suffix = this->PointSuffix;
  std::ostringstream skipped;
  for (vtkIdType col = 0; col < table->GetNumberOfColumns(); ++col)
  {
    vtkAbstractArray* column = table->GetColumn(col);
    const char* cname = column ? column->GetName() : nullptr;
    if (!cname || suffix.empty())
    {
      continue;
    }
    const std::string arrayName = cname;
    if (arrayName.size() <= suffix.size() ||
      arrayName.compare(arrayName.size() - suffix.size(), suffix.size(), suffix) != 0)
    {
      continue;
    }
    auto* data = vtkDataArray::SafeDownCast(column);
    if (!data || data->GetNumberOfComponents() != 3 ||
      static_cast<std::size_t>(data->GetNumberOfTuples()) != rows)
    {
      skipped << (skipped.tellp() > 0 ? ", " : "") << arrayName;
      continue;
    }
    const std::string point = arrayName.substr(0, arrayName.size() - suffix.size());
    if (idOf.count(point))
    {
      continue; // a vtkTable cannot hold two columns of one name; defensive
    }

    // The contract stores vtkDoubleArray, read in place (O(log n) per point);
    // other numeric types are converted once per execution.
    vtkSmartPointer<vtkDoubleArray> doubles = vtkDoubleArray::SafeDownCast(data);
    if (!doubles)
    {
      doubles = vtkSmartPointer<vtkDoubleArray>::New();
      doubles->DeepCopy(data);
    }
    const double* values = rows ? doubles->GetPointer(0) : nullptr;

    double p[3] = { 0.0, 0.0, 0.0 };
    const bool ok = rows > 0 && imu::interpolate(t, values, 3, when, p);
    if (!ok)
    {
      // Fallback: the nearest finite sample at or before the time, else the
      // origin (documented in the header); the point is flagged invalid.
      std::size_t row = 0;
      p[0] = p[1] = p[2] = 0.0;
      if (rows > 0 && imu::nearestFiniteRow(values, 3, rows, at.i0, row))
      {
        for (int c = 0; c < 3; ++c)
        {
          p[c] = values[row * 3 + c];
        }
      }
    }
    const vtkIdType id = points->InsertNextPoint(p);
    names->InsertNextValue(point);
    valid->InsertNextValue(ok ? 1 : 0);
    isValid.push_back(ok);
    idOf[point] = id;
    if (ok)
    {
      verts->InsertNextCell(1, &id);
    }
  }
  const std::string skippedText = skipped.str();
  this->WarnOnce(skippedText.empty() ? std::string()
                                     : "arrays ending in '" + suffix +
        "' skipped (not 3 components or wrong length): " + skippedText,
    this->LastArrayWarning);

  vtkNew<vtkCellArray> lines;
  std::vector<std::string> malformed;
  const auto pairs = ParseSegments(this->Segments, malformed);
  std::vector<std::string> unknown;
  for (const auto& pr : pairs)
  {
    const auto a = idOf.find(pr.first);
    const auto b = idOf.find(pr.second);
    for (const auto* missing : { &pr.first, &pr.second })
    {
      if (!idOf.count(*missing))
      {
        bool seen = false;
        for (const auto& u : unknown)
        {
          seen = seen || u == *missing;
        }
        if (!seen)
        {
          unknown.push_back(*missing);
        }
      }
    }
    if (a == idOf.end() || b == idOf.end() || !isValid[a->second] || !isValid[b->second])
    {
      continue;
    }
    const vtkIdType ids[2] = { a->second, b->second };
    lines->InsertNextCell(2, ids);
  }
  std::ostringstream segmentProblems;
  if (!unknown.empty())
  {
    segmentProblems << "Segments name unknown points (no '<name>" << suffix << "' array):";
    for (const auto& u : unknown)
    {
      segmentProblems << " " << u;
    }
  }
  if (!malformed.empty())
  {
    segmentProblems << (unknown.empty() ? "" : "; ")
                    << "malformed Segments entries (expected a:b):";
    for (const auto& m : malformed)
    {
      segmentProblems << " '" << m << "'";
    }
  }
  this->WarnOnce(segmentProblems.str(), this->LastSegmentWarning);

  output->Initialize();
  output->SetPoints(points);
  output->SetVerts(verts);
  output->SetLines(lines);
  output->GetPointData()->AddArray(names);
  output->GetPointData()->AddArray(valid);
  output->GetFieldData()->ShallowCopy(table->GetFieldData());
  output->GetInformation()->Set(vtkDataObject::DATA_TIME_STEP(), when);
  return 1;
}
