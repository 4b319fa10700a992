// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkIMUOpticalComparison
 * @brief   IMU joint angles against an optical system's, as the thesis compared them.
 *
 * Input 0: the IMU joint-angle table (e.g. IMUSkeleton's port 1); input 1: the optical
 * one (`<joint>_JNTANG` in deg, own clock and rate). A thin adapter over
 * imu::optical::compare (Core/include/imu/optical/Comparison.h): time alignment
 * (Synchronization: claps, cross-correlation of SyncJoint's SyncComponent within
 * MaximumLag, a manual offset, or a hardware trigger; ManualOffset corrects the first
 * two), resampling to ResampleRate (0: the slower system's), MeanMatching and the IMU
 * post-filter (IMULowPass Hz, IMULowPassOrder; 0: off) as the thesis used them.
 * Output 0: one row per joint and component with RMSE, RMSE after removing the mean
 * offset, Pearson r, range of motion of both, mean offset, Bland-Altman bias and limits
 * of agreement and the lag; field data ComparisonLag, ComparisonSync, ComparisonOptions.
 * Output 1: the aligned angles on the common grid (`<joint>_imu_JNTANG`,
 * `<joint>_optical_JNTANG`) for the plots.
 */
#ifndef vtkIMUOpticalComparison_h
#define vtkIMUOpticalComparison_h

#include "IMUFiltersModule.h" // for export macro
#include "vtkTableAlgorithm.h"

#include <string> // for SyncJoint

class IMUFILTERS_EXPORT vtkIMUOpticalComparison : public vtkTableAlgorithm
{
public:
  static vtkIMUOpticalComparison* New();
  vtkTypeMacro(vtkIMUOpticalComparison, vtkTableAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum Synchronizations
  {
    SYNC_CLAPS = 0,
    SYNC_CROSS_CORRELATION = 1,
    SYNC_MANUAL = 2,
    SYNC_HARDWARE_TRIGGER = 3
  };

  ///@{
  /// How the two clocks are aligned. Default 0 (claps).
  vtkSetClampMacro(Synchronization, int, 0, 3);
  vtkGetMacro(Synchronization, int);
  ///@}

  ///@{
  /// Cross-correlation: the joint (without _JNTANG) and its component. Default knee_right, 0.
  vtkSetStdStringFromCharMacro(SyncJoint);
  vtkGetCharFromStdStringMacro(SyncJoint);
  vtkSetClampMacro(SyncComponent, int, 0, 2);
  vtkGetMacro(SyncComponent, int);
  ///@}

  ///@{
  /// Cross-correlation search range, s. Default 10.
  vtkSetClampMacro(MaximumLag, double, 0.0, 1e5);
  vtkGetMacro(MaximumLag, double);
  ///@}

  ///@{
  /// s added to the optical clock: the lag itself (Manual) or a correction. Default 0.
  vtkSetMacro(ManualOffset, double);
  vtkGetMacro(ManualOffset, double);
  ///@}

  ///@{
  /// The common rate, Hz; 0: the slower system's. Default 0.
  vtkSetClampMacro(ResampleRate, double, 0.0, 1e6);
  vtkGetMacro(ResampleRate, double);
  ///@}

  ///@{
  /// Shift the IMU angles to the optical ones' mean, per component. Default off.
  vtkSetMacro(MeanMatching, bool);
  vtkGetMacro(MeanMatching, bool);
  vtkBooleanMacro(MeanMatching, bool);
  ///@}

  ///@{
  /// Zero-phase Butterworth low-pass of the IMU angles, Hz (0: off; the thesis: 1) and its order
  /// (4).
  vtkSetClampMacro(IMULowPass, double, 0.0, 1e6);
  vtkGetMacro(IMULowPass, double);
  vtkSetClampMacro(IMULowPassOrder, int, 1, 12);
  vtkGetMacro(IMULowPassOrder, int);
  ///@}

protected:
  vtkIMUOpticalComparison();
  ~vtkIMUOpticalComparison() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;

  int Synchronization = SYNC_CLAPS;
  std::string SyncJoint = "knee_right";
  int SyncComponent = 0;
  double MaximumLag = 10.0;
  double ManualOffset = 0.0;
  double ResampleRate = 0.0;
  bool MeanMatching = false;
  double IMULowPass = 0.0;
  int IMULowPassOrder = 4;

private:
  vtkIMUOpticalComparison(const vtkIMUOpticalComparison&) = delete;
  void operator=(const vtkIMUOpticalComparison&) = delete;
};

#endif
