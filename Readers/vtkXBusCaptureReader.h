// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkXBusCaptureReader
 * @brief   Reads a raw XBus capture (*.xbuscap) of a live session into the data contract.
 *
 * A capture holds the bytes exactly as each device sent them, with their
 * arrival times (format in Core/include/imu/XBusCapture.h). The reader runs
 * them through the same XBus parser, MTData2 decoder and row assembler as the
 * live base-station source (imu::xbus::readCapture), so a recorded session
 * decodes to the table the live stream showed: a `time` column (row /
 * SamplingFrequency), `<point>_ACCEL`, `_GYRO`, `_MAGN` and, when the devices
 * sent orientation, `_ORNT`, with NaN for samples missing by the packet
 * counters (see vtkIMUTableConversion for the field data).
 *
 * The field data also carries the decoder's counters:
 * - `XBusDecoderPoints` (strings) and `XBusDecoderCounters` (int64, one tuple
 *   per device, components named records, samples, bytes, frames, badChecksum,
 *   badLength, truncated, unknownMid, unknownDataId, malformedData, bytesSkipped);
 * - `XBusAssemblerCounters` (int64, 1 tuple: gapSamples, lateSamples, missingCells);
 * - `XBusCaptureCutOff` (int, 1 when the file ended mid-record, e.g. after a kill)
 *   and `XBusCaptureWarnings` (strings).
 *
 * A file that is not a capture gives an error naming the file and the byte
 * offset, and an empty output; a capture cut off mid-record is read up to its
 * last whole record, with a warning.
 */
#ifndef vtkXBusCaptureReader_h
#define vtkXBusCaptureReader_h

#include "IMUReadersModule.h" // for export macro
#include "vtkTableAlgorithm.h"

#include <string>

class IMUREADERS_EXPORT vtkXBusCaptureReader : public vtkTableAlgorithm
{
public:
  static vtkXBusCaptureReader* New();
  vtkTypeMacro(vtkXBusCaptureReader, vtkTableAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// The *.xbuscap file to read.
  vtkSetStringMacro(FileName);
  vtkGetStringMacro(FileName);
  ///@}

  /// Returns 1 when `fname` is an existing file that begins with the capture magic line.
  int CanReadFile(const char* fname);

  /// The message of the last failed read (empty after a successful one).
  const char* GetLastError() const { return this->LastError.c_str(); }

protected:
  vtkXBusCaptureReader();
  ~vtkXBusCaptureReader() override;

  int RequestData(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;

  char* FileName = nullptr;
  std::string LastError;

private:
  vtkXBusCaptureReader(const vtkXBusCaptureReader&) = delete;
  void operator=(const vtkXBusCaptureReader&) = delete;
};

#endif
