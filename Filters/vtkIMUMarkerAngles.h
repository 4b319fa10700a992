// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkIMUMarkerAngles
 * @brief   Joint angles from optical markers, with the IMU skeleton's conventions.
 *
 * Input: a marker table (`<marker>_POS` in m, e.g. from the C3D or TRC reader, after
 * IMUGapFill). A thin adapter over imu::optical::markerJointAngles
 * (Core/include/imu/optical/MarkerAngles.h): segment frames from the chosen MarkerSet
 * (the thesis's 30 markers), joint centres by the usual regressions, ISB joint angles
 * and the thesis's included angle exactly as IMUSkeleton computes them. Mapping renames
 * the set's markers to the file's labels ("asis_left=LASI, c7=C7"). Output 0: the joint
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
  /// The marker set: 0 the thesis's 30 markers. Default 0.
  vtkSetClampMacro(MarkerSet, int, 0, 0);
  vtkGetMacro(MarkerSet, int);
  ///@}

  ///@{
  /// "set name=file label" entries (',' ';' or new lines). Default empty.
  vtkSetStdStringFromCharMacro(Mapping);
  vtkGetCharFromStdStringMacro(Mapping);
  ///@}

protected:
  vtkIMUMarkerAngles();
  ~vtkIMUMarkerAngles() override;

  int RequestData(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;

  int MarkerSet = 0;
  std::string Mapping;

private:
  vtkIMUMarkerAngles(const vtkIMUMarkerAngles&) = delete;
  void operator=(const vtkIMUMarkerAngles&) = delete;
};

#endif
