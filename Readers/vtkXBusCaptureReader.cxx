// SPDX-License-Identifier: BSD-3-Clause
#include "vtkXBusCaptureReader.h"

#include "vtkIMUTableConversion.h"

#include "imu/base/FileIO.h"
#include "imu/live/xbus/XBusCapture.h"

#include "vtkFieldData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkStringArray.h"
#include "vtkTable.h"
#include "vtkTypeInt64Array.h"

#include <fstream>
#include <string>

vtkStandardNewMacro(vtkXBusCaptureReader);

vtkXBusCaptureReader::vtkXBusCaptureReader() = default;

int vtkXBusCaptureReader::CanReadFile(const char* fname)
{
  // Never open a FIFO or a device to find out (File > Open would hang).
  if (!fname || !imu::io::isRegularFile(fname))
  {
    return 0;
  }
  std::ifstream in(fname, std::ios::binary);
  const std::string magic = imu::xbus::CaptureMagic;
  std::string first(magic.size() + 1, '\0');
  if (!in.read(&first[0], static_cast<std::streamsize>(first.size())))
  {
    return 0;
  }
  return first == magic + "\n" ? 1 : 0;
}

namespace
{
/// The decoder counters of the report as field data (see the class comment).
void addCounters(const imu::xbus::CaptureReport& report, vtkFieldData* fd)
{
  static const char* names[] = { "records", "samples", "bytes", "frames", "badChecksum",
    "badLength", "truncated", "unknownMid", "unknownDataId", "malformedData", "bytesSkipped" };
  constexpr int n = static_cast<int>(sizeof(names) / sizeof(names[0]));
  vtkNew<vtkStringArray> points;
  points->SetName("XBusDecoderPoints");
  vtkNew<vtkTypeInt64Array> counters;
  counters->SetName("XBusDecoderCounters");
  counters->SetNumberOfComponents(n);
  for (int c = 0; c < n; ++c)
  {
    counters->SetComponentName(c, names[c]);
  }
  for (std::size_t d = 0; d < report.devices.size(); ++d)
  {
    points->InsertNextValue(report.devices[d].point);
    const imu::xbus::ParserStats& s = report.parser[d];
    const std::uint64_t values[n] = { report.records[d], report.samples[d], s.bytes, s.frames,
      s.badChecksum, s.badLength, s.truncated, s.unknownMid, s.unknownDataId, s.malformedData,
      s.bytesSkipped };
    vtkTypeInt64 tuple[n];
    for (int c = 0; c < n; ++c)
    {
      tuple[c] = static_cast<vtkTypeInt64>(values[c]);
    }
    counters->InsertNextTypedTuple(tuple);
  }
  fd->AddArray(points);
  fd->AddArray(counters);

  vtkNew<vtkTypeInt64Array> assembler;
  assembler->SetName("XBusAssemblerCounters");
  assembler->SetNumberOfComponents(3);
  assembler->SetComponentName(0, "gapSamples");
  assembler->SetComponentName(1, "lateSamples");
  assembler->SetComponentName(2, "missingCells");
  const vtkTypeInt64 a[3] = { static_cast<vtkTypeInt64>(report.gapSamples),
    static_cast<vtkTypeInt64>(report.lateSamples), static_cast<vtkTypeInt64>(report.missingCells) };
  assembler->InsertNextTypedTuple(a);
  fd->AddArray(assembler);

  vtkNew<vtkIntArray> cutOff;
  cutOff->SetName("XBusCaptureCutOff");
  cutOff->InsertNextValue(report.cutOff ? 1 : 0);
  fd->AddArray(cutOff);

  vtkNew<vtkStringArray> warnings;
  warnings->SetName("XBusCaptureWarnings");
  for (const auto& w : report.warnings)
  {
    warnings->InsertNextValue(w);
  }
  fd->AddArray(warnings);
}
} // namespace

void vtkXBusCaptureReader::ReadFile(const std::string& fileName, vtkTable* output)
{
  // readCapture's errors name the file and the byte offset.
  imu::xbus::CaptureReport report;
  const imu::SignalTable table =
    imu::xbus::readCapture(fileName, report, [this](double f) { this->UpdateProgress(0.95 * f); });
  vtkIMUTableConversion::ToVTK(table, output);
  addCounters(report, output->GetFieldData());
  if (report.cutOff || report.errors() > 0 || report.gapSamples > 0 || report.lateSamples > 0)
  {
    std::string text;
    for (const auto& w : report.warnings)
    {
      text += "\n  " + w;
    }
    vtkWarningMacro(<< fileName << ": decoded " << table.rows() << " rows with:" << text);
  }
}
