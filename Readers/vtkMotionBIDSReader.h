// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkMotionBIDSReader
 * @brief   Reads one tracking system of a Motion-BIDS recording into a vtkTable.
 *
 * FileName is the `*_motion.tsv` or the `*_channels.tsv` of the recording; the
 * channels.tsv and motion.json siblings are found by the BIDS naming and
 * inheritance rules. The output follows the project's data contract (see
 * vtkIMUTableConversion): a `time` column in seconds (from a LATENCY channel, or
 * row / SamplingFrequency), one array `<point>_<TYPE>` per tracked point and
 * type, SI units, quaternions (w, x, y, z), and the sidecar fields in field data.
 *
 * All parsing is done by imu::bids::read (Core). A malformed recording gives an
 * error naming file, line and column, and an empty output. The whole trial is one
 * table: no time steps are advertised.
 *
 * Memory: motion.tsv is parsed as it is read (4 MiB pieces) straight into the output's
 * arrays (imu::bids::SampleSink), so reading holds the table once (8 bytes per value)
 * and a piece of the file; one hour of 16 sensors at 148 Hz (1.25 GB of text) peaks at
 * 0.65 GiB with the interpreter (Benchmarks/bench_long_session.py).
 */
#ifndef vtkMotionBIDSReader_h
#define vtkMotionBIDSReader_h

#include "IMUReadersModule.h" // for export macro
#include "vtkIMUTableReader.h"

#include <string>

class IMUREADERS_EXPORT vtkMotionBIDSReader : public vtkIMUTableReader
{
public:
  static vtkMotionBIDSReader* New();
  vtkTypeMacro(vtkMotionBIDSReader, vtkIMUTableReader);

  /**
   * Returns 1 when `fname` names an existing `*_motion.tsv` or `*_channels.tsv`
   * file (the name check of the ReaderFactory; the content is checked on reading).
   */
  int CanReadFile(const char* fname) override;

protected:
  vtkMotionBIDSReader();
  ~vtkMotionBIDSReader() override = default;

  void ReadFile(const std::string& fileName, vtkTable* output) override;

private:
  vtkMotionBIDSReader(const vtkMotionBIDSReader&) = delete;
  void operator=(const vtkMotionBIDSReader&) = delete;
};

#endif
