// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkOpenSimWriter
 * @brief   Writes a contract table as an OpenSim `.mot` (joint angles) or OpenSense `.sto`
 * (quaternions).
 *
 * Content Motion (`.mot`, as OpenSim's inverse kinematics writes it): the table's
 * `<joint>_JNTANG` signals as columns `<joint>_<component>` in degrees
 * (hip_right_flexion, ...), other signals as `<point>_<TYPE>_<component>`; header
 * Coordinates, version=1, nRows, nColumns, inDegrees=yes. Content Quaternions (`.sto`,
 * what OpenSense's IMU inverse kinematics reads): the `<point>_ORNT` signals as `w,x,y,z`
 * per sensor, labelled with OpenSense's frame names (pelvis_imu, femur_r_imu, ...) when
 * OpenSenseNames is on; header DataRate, DataType=Quaternion, version=3, OpenSimVersion.
 * The format is imu::opensim (Core, imu/io/OpenSim.h). Errors name the file.
 */
#ifndef vtkOpenSimWriter_h
#define vtkOpenSimWriter_h

#include "IMUReadersModule.h" // for export macro
#include "vtkIMUTableWriter.h"

class IMUREADERS_EXPORT vtkOpenSimWriter : public vtkIMUTableWriter
{
public:
  static vtkOpenSimWriter* New();
  vtkTypeMacro(vtkOpenSimWriter, vtkIMUTableWriter);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum ContentType
  {
    Motion = 0,     ///< .mot: joint angles (and any other signals)
    Quaternions = 1 ///< .sto: the ORNT signals for OpenSense
  };

  ///@{
  /// Motion (default) or Quaternions.
  vtkSetClampMacro(Content, int, Motion, Quaternions);
  vtkGetMacro(Content, int);
  ///@}

  ///@{
  /// Quaternions: label sensors with OpenSense's frame names (default on).
  vtkSetMacro(OpenSenseNames, bool);
  vtkGetMacro(OpenSenseNames, bool);
  vtkBooleanMacro(OpenSenseNames, bool);
  ///@}

  ///@{
  /// 0 (default): the shortest form that reads back exactly; 1..17: rounded.
  vtkSetClampMacro(SignificantDigits, int, 0, 17);
  vtkGetMacro(SignificantDigits, int);
  ///@}

protected:
  vtkOpenSimWriter();
  ~vtkOpenSimWriter() override;

  void WriteTable(const imu::SignalTable& table, const std::string& fileName) override;

  int Content = Motion;
  bool OpenSenseNames = true;
  int SignificantDigits = 0;

private:
  vtkOpenSimWriter(const vtkOpenSimWriter&) = delete;
  void operator=(const vtkOpenSimWriter&) = delete;
};

#endif
