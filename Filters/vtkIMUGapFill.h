// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkIMUGapFill
 * @brief   Fills occluded-marker gaps in an optical marker table (`<marker>_POS`).
 *
 * A thin adapter over imu::optical::fillGaps (Core/include/imu/optical/GapFill.h): gaps
 * up to MaximumGap seconds are filled by the rigid motion of three or more markers of
 * the same cluster (RigidBody; Clusters lists the markers of each segment) or else by a
 * not-a-knot cubic spline through SplineSupport seen samples on each side (Spline);
 * longer gaps, gaps at the ends and gaps no method can fill stay NaN. The field data
 * GapFillReport says per marker what was filled and what was left, and the n/a counts
 * are updated. Other arrays pass unchanged.
 */
#ifndef vtkIMUGapFill_h
#define vtkIMUGapFill_h

#include "IMUFiltersModule.h" // for export macro
#include "vtkTableAlgorithm.h"

#include <string> // for Clusters

class IMUFILTERS_EXPORT vtkIMUGapFill : public vtkTableAlgorithm
{
public:
  static vtkIMUGapFill* New();
  vtkTypeMacro(vtkIMUGapFill, vtkTableAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// Longest gap filled, s. Default 0.2.
  vtkSetClampMacro(MaximumGap, double, 0.0, 1e6);
  vtkGetMacro(MaximumGap, double);
  ///@}

  ///@{
  /// Fill by the cubic spline. Default on.
  vtkSetMacro(Spline, bool);
  vtkGetMacro(Spline, bool);
  vtkBooleanMacro(Spline, bool);
  ///@}

  ///@{
  /// Fill by the rigid motion of the marker's cluster (tried first). Default on.
  vtkSetMacro(RigidBody, bool);
  vtkGetMacro(RigidBody, bool);
  vtkBooleanMacro(RigidBody, bool);
  ///@}

  ///@{
  /// Seen samples the spline uses on each side of a gap. Default 10.
  vtkSetClampMacro(SplineSupport, int, 1, 1000);
  vtkGetMacro(SplineSupport, int);
  ///@}

  ///@{
  /// Marker clusters, one per segment: marker names separated by spaces or commas, the
  /// clusters by semicolons or new lines ("LASI RASI LPSI RPSI; LTHI LKNE LKNM"). Default
  /// empty (no rigid fill).
  vtkSetStdStringFromCharMacro(Clusters);
  vtkGetCharFromStdStringMacro(Clusters);
  ///@}

protected:
  vtkIMUGapFill();
  ~vtkIMUGapFill() override;

  int RequestData(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;

  double MaximumGap = 0.2;
  bool Spline = true;
  bool RigidBody = true;
  int SplineSupport = 10;
  std::string Clusters;

private:
  vtkIMUGapFill(const vtkIMUGapFill&) = delete;
  void operator=(const vtkIMUGapFill&) = delete;
};

#endif
