// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkIMUMarkerAngles
 * @brief   Joint angles from optical markers, with the IMU skeleton's conventions.
 *
 * Input: a marker table (`<marker>_POS` in m, e.g. from the C3D or TRC reader, after
 * IMUGapFill). A thin adapter over imu::optical::markerJointAngles
 * (Core/include/imu/optical/MarkerAngles.h): segment frames from the chosen MarkerSet
 * (the thesis's 30 markers, Plug-in-Gait lower or full body), joint centres by the usual
 * regressions (hip: Harrington or Davis; Plug-in-Gait's chord for knee and ankle), ISB joint angles
 * and the thesis's included angle exactly as IMUSkeleton computes them. Mapping renames
 * the set's markers to the file's labels ("asis_left=LASI, c7=C7"), MappingFile reads the
 * same entries from a file. Output 0: the joint
 * angles (`<joint>_JNTANG`, `<joint>_included_JNTANG`, deg); output 1: the joint centres
 * (`<landmark>_POS`, m) for a second stick figure (IMUPointsFromTable). A marker the set
 * needs and the table lacks is an error naming it.
 */
#ifndef vtkIMUMarkerAngles_h
#define vtkIMUMarkerAngles_h

#include "IMUFiltersModule.h" // for export macro
#include "vtkTableAlgorithm.h"

#include <string> // for Mapping

class IMUFILTERS_EXPORT vtkIMUMarkerAngles : public vtkTableAlgorithm
{
public:
  static vtkIMUMarkerAngles* New();
  vtkTypeMacro(vtkIMUMarkerAngles, vtkTableAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// The marker set: 0 the thesis's 30 markers, 1 Plug-in-Gait lower body (Helen Hayes),
  /// 2 Plug-in-Gait full body. Default 0.
  vtkSetClampMacro(MarkerSet, int, 0, 2);
  vtkGetMacro(MarkerSet, int);
  ///@}

  ///@{
  /// The hip joint centre regression: 0 Harrington et al. 2007, 1 Davis et al. 1991
  /// (Plug-in-Gait's). Default 0.
  vtkSetClampMacro(HipRegression, int, 0, 1);
  vtkGetMacro(HipRegression, int);
  ///@}

  ///@{
  /// "set name=file label" entries (',' ';' or new lines). Default empty.
  vtkSetStdStringFromCharMacro(Mapping);
  vtkGetCharFromStdStringMacro(Mapping);
  ///@}

  ///@{
  /// A mapping file: the same entries, one per line ('#' starts a comment); entries of
  /// Mapping override it. Default empty (none).
  vtkSetStdStringFromCharMacro(MappingFile);
  vtkGetCharFromStdStringMacro(MappingFile);
  ///@}

  ///@{
  /// Subject measures (m; left, right): leg length (Davis), knee, ankle and elbow widths
  /// (Plug-in-Gait). 0 = from the table's metadata (a C3D's PROCESSING group), else the
  /// leg length from the markers and typical adult widths (said in the field data
  /// MarkerAnglesNotes). Default 0.
  vtkSetVector2Macro(LegLength, double);
  vtkGetVector2Macro(LegLength, double);
  vtkSetVector2Macro(KneeWidth, double);
  vtkGetVector2Macro(KneeWidth, double);
  vtkSetVector2Macro(AnkleWidth, double);
  vtkGetVector2Macro(AnkleWidth, double);
  vtkSetVector2Macro(ElbowWidth, double);
  vtkGetVector2Macro(ElbowWidth, double);
  ///@}

  ///@{
  /// Marker diameter (m); 0 = from the metadata, else 14 mm. Default 0.
  vtkSetClampMacro(MarkerDiameter, double, 0.0, 0.1);
  vtkGetMacro(MarkerDiameter, double);
  ///@}

protected:
  vtkIMUMarkerAngles();
  ~vtkIMUMarkerAngles() override;

  int RequestData(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;

  int MarkerSet = 0;
  int HipRegression = 0;
  std::string Mapping;
  std::string MappingFile;
  double LegLength[2] = { 0.0, 0.0 };
  double KneeWidth[2] = { 0.0, 0.0 };
  double AnkleWidth[2] = { 0.0, 0.0 };
  double ElbowWidth[2] = { 0.0, 0.0 };
  double MarkerDiameter = 0.0;

private:
  vtkIMUMarkerAngles(const vtkIMUMarkerAngles&) = delete;
  void operator=(const vtkIMUMarkerAngles&) = delete;
};

#endif
