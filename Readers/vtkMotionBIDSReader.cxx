// SPDX-License-Identifier: BSD-3-Clause
#include "vtkMotionBIDSReader.h"

#include "vtkIMUTableConversion.h"

#include "imu/base/FileIO.h"
#include "imu/io/MotionBIDS.h"

#include "vtkDoubleArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"
#include "vtkSmartPointer.h"
#include "vtkTable.h"

#include <fstream>
#include <new>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkMotionBIDSReader);

namespace
{
/// The output's arrays as the parser's storage: every value is parsed straight into its
/// column (no second copy of the trial). Growing or shrinking reallocates the arrays
/// (realloc, which moves the pages of a large block without copying them).
class ArraySink : public imu::bids::SampleSink
{
public:
  void begin(const imu::SignalTable& layout) override
  {
    this->Time = vtkSmartPointer<vtkDoubleArray>::New();
    this->Columns.clear();
    for (const auto& s : layout.signals)
    {
      auto a = vtkSmartPointer<vtkDoubleArray>::New();
      a->SetNumberOfComponents(s.components());
      this->Columns.push_back(a);
    }
  }
  void reserve(std::size_t rows, std::size_t, double*& time, std::vector<double*>& signals) override
  {
    const vtkIdType n = static_cast<vtkIdType>(rows);
    // SetNumberOfValues keeps the values below `rows` (Resize, realloc); a failed
    // allocation is an exception, so no row is written where there is no room.
    auto size = [&](vtkDoubleArray* a)
    {
      if (!a->SetNumberOfValues(n * a->GetNumberOfComponents()))
      {
        throw std::bad_alloc();
      }
      return a->GetPointer(0);
    };
    time = size(this->Time);
    for (std::size_t k = 0; k < this->Columns.size(); ++k)
    {
      signals[k] = size(this->Columns[k]);
    }
  }
  vtkSmartPointer<vtkDoubleArray> Time;
  std::vector<vtkSmartPointer<vtkDoubleArray>> Columns;
};
}

vtkMotionBIDSReader::vtkMotionBIDSReader() = default;

int vtkMotionBIDSReader::CanReadFile(const char* fname)
{
  if (!fname)
  {
    return 0;
  }
  const std::string name(fname);
  auto endsWith = [&](const std::string& tail)
  {
    return name.size() >= tail.size() &&
      name.compare(name.size() - tail.size(), tail.size(), tail) == 0;
  };
  if (!endsWith("_motion.tsv") && !endsWith("_channels.tsv"))
  {
    return 0;
  }
  // Never open a FIFO or a device to find out (File > Open would hang).
  return imu::io::isRegularFile(name) ? 1 : 0;
}

void vtkMotionBIDSReader::ReadFile(const std::string& fileName, vtkTable* output)
{
  ArraySink sink;
  std::size_t rows = 0;
  const imu::SignalTable table =
    imu::bids::read(fileName, sink, rows, [this](double f) { this->UpdateProgress(0.95 * f); });
  std::vector<vtkDoubleArray*> columns(sink.Columns.begin(), sink.Columns.end());
  vtkIMUTableConversion::ToVTK(table, sink.Time, columns, output);
}
