// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkIMUOpticalOverlay
 * @brief   The optical stick figure in the IMU skeleton's frame, for one 3D view.
 *
 * Input 0: the optical joint centres (IMUMarkerAngles' Centres, `<landmark>_POS` in the
 * lab's frame); input 1: the IMU skeleton's (IMUSkeleton's JointCentres); optional input 2:
 * IMUOpticalComparison's Metrics, whose field data ComparisonLag then gives the lag. A
 * thin adapter over imu::optical::overlayOnImu (Core/include/imu/optical/Overlay.h): the
 * lab's vertical (Auto or an axis), a turn about it and a shift fitted by least squares
 * over the landmarks both hold (Anchor Constant), or the optical pelvis put on the IMU
 * pelvis at every sample (PelvisPerFrame, for a skeleton that does not travel). Output:
 * the optical landmarks in the IMU frame on the IMU clock, with the fit in the field data
 * (OverlayHeadingDeg, OverlayVertical, OverlayRMS, OverlayNotes); draw it with
 * IMUPointsFromTable beside the IMU skeleton.
 */
#ifndef vtkIMUOpticalOverlay_h
#define vtkIMUOpticalOverlay_h

#include "IMUFiltersModule.h" // for export macro
#include "vtkTableAlgorithm.h"

class IMUFILTERS_EXPORT vtkIMUOpticalOverlay : public vtkTableAlgorithm
{
public:
  static vtkIMUOpticalOverlay* New();
  vtkTypeMacro(vtkIMUOpticalOverlay, vtkTableAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// s, optical time = IMU time + Lag (used when input 2 is not connected). Default 0.
  vtkSetMacro(Lag, double);
  vtkGetMacro(Lag, double);
  ///@}

  ///@{
  /// The lab's up axis: 0 Auto, 1 +X, 2 +Y, 3 +Z, 4 -X, 5 -Y, 6 -Z. Default 0.
  vtkSetClampMacro(LabVertical, int, 0, 6);
  vtkGetMacro(LabVertical, int);
  ///@}

  ///@{
  /// 0 PelvisPerFrame, 1 Constant. Default 0.
  vtkSetClampMacro(Anchor, int, 0, 1);
  vtkGetMacro(Anchor, int);
  ///@}

protected:
  vtkIMUOpticalOverlay();
  ~vtkIMUOpticalOverlay() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;

  double Lag = 0.0;
  int LabVertical = 0;
  int Anchor = 0;

private:
  vtkIMUOpticalOverlay(const vtkIMUOpticalOverlay&) = delete;
  void operator=(const vtkIMUOpticalOverlay&) = delete;
};

#endif
