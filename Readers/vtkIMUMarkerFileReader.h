// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkIMUMarkerFileReader
 * @brief   Base of the optical marker readers: the marker table, and the markers as
 *          points at the animation time.
 *
 * Port 0 is the marker table of the contract (`time`, `<marker>_POS` in m); the last
 * output port is vtkPolyData: one point per marker at the requested time with lines
 * between none (vtkIMUPointsFromTable's points: `name`, `valid`), so a file opened in
 * ParaView shows its markers in the 3D view and follows the animation. The file is read
 * once per file name, modification time and property change (RequestInformation reads
 * it to advertise the time steps); a time change only resamples the points. A read that
 * fails empties every output, as vtkIMUTableReader's.
 */
#ifndef vtkIMUMarkerFileReader_h
#define vtkIMUMarkerFileReader_h

#include "IMUReadersModule.h" // for export macro
#include "vtkIMUTableReader.h"
#include "vtkNew.h" // for the cached table

#include <string> // for the cache key

class vtkTable;

class IMUREADERS_EXPORT vtkIMUMarkerFileReader : public vtkIMUTableReader
{
public:
  vtkTypeMacro(vtkIMUMarkerFileReader, vtkIMUTableReader);

protected:
  /// `tablePorts`: the table outputs before the points port (1 or more).
  explicit vtkIMUMarkerFileReader(int tablePorts);
  ~vtkIMUMarkerFileReader() override;

  int FillOutputPortInformation(int port, vtkInformation* info) override;
  int RequestInformation(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;
  /// Port 0 and the points; a subclass fills its other table ports after calling this
  /// (returns 0 when the read failed: the outputs are then empty).
  int RequestData(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;

  /// Reads the file into the cache when it is not current; 1 on success.
  int EnsureRead();
  /// Called when the cache is dropped (a subclass clears what ReadFile kept).
  virtual void ClearExtra() {}

  vtkNew<vtkTable> Markers; ///< the cached marker table
  int PointsPort = 1;

private:
  std::string CachedName;
  long long CachedFileTime = 0;
  vtkMTimeType CachedMTime = 0;
  bool CacheValid = false;

  vtkIMUMarkerFileReader(const vtkIMUMarkerFileReader&) = delete;
  void operator=(const vtkIMUMarkerFileReader&) = delete;
};

#endif
