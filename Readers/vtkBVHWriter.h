// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkBVHWriter
 * @brief   Writes the skeleton's motion (IMU Skeleton's JointCentres) as Biovision Hierarchy (BVH).
 *
 * The input is the JointCentres table of IMU Skeleton (`<landmark>_POS` and
 * `<segment>_ORNT` over the trial). The hierarchy is the body model's chain from the
 * pelvis with offsets from the segment lengths, one frame per row; y up (x East, z
 * South), lengths in UnitsPerMetre (100: cm). Format and checks: imu::bvh (Core,
 * imu/body/BVH.h). Rows with a missing segment repeat the previous frame (a warning
 * counts them). Errors name the file.
 */
#ifndef vtkBVHWriter_h
#define vtkBVHWriter_h

#include "IMUReadersModule.h" // for export macro
#include "vtkIMUTableWriter.h"

class IMUREADERS_EXPORT vtkBVHWriter : public vtkIMUTableWriter
{
public:
  static vtkBVHWriter* New();
  vtkTypeMacro(vtkBVHWriter, vtkIMUTableWriter);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// BVH length units per metre: 100 (default, centimetres) or 1 (metres), ...
  vtkSetClampMacro(UnitsPerMetre, double, 1e-3, 1e6);
  vtkGetMacro(UnitsPerMetre, double);
  ///@}

protected:
  vtkBVHWriter();
  ~vtkBVHWriter() override;

  void WriteTable(const imu::SignalTable& table, const std::string& fileName) override;

  double UnitsPerMetre = 100.0;

private:
  vtkBVHWriter(const vtkBVHWriter&) = delete;
  void operator=(const vtkBVHWriter&) = delete;
};

#endif
