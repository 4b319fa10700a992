// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkXBusCaptureReader
 * @brief   Reads a raw XBus capture (*.xbuscap) of a live session into the data contract.
 *
 * A capture holds the bytes exactly as each device sent them, with their
 * arrival times (format in Core/include/imu/live/xbus/XBusCapture.h). The reader runs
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
#include "vtkIMUTableReader.h"

#include <string>

class IMUREADERS_EXPORT vtkXBusCaptureReader : public vtkIMUTableReader
{
public:
  static vtkXBusCaptureReader* New();
  vtkTypeMacro(vtkXBusCaptureReader, vtkIMUTableReader);

  /// Returns 1 when `fname` is an existing file that begins with the capture magic line.
  int CanReadFile(const char* fname) override;

protected:
  vtkXBusCaptureReader();
  ~vtkXBusCaptureReader() override = default;

  void ReadFile(const std::string& fileName, vtkTable* output) override;

private:
  vtkXBusCaptureReader(const vtkXBusCaptureReader&) = delete;
  void operator=(const vtkXBusCaptureReader&) = delete;
};

#endif
