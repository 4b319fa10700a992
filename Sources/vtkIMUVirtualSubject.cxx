// SPDX-License-Identifier: BSD-3-Clause
#include "vtkIMUVirtualSubject.h"

#include "vtkIMUTableConversion.h"

#include "imu/sim/VirtualSubject.h"

#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkTable.h"

#include <exception>
#include <string>

vtkStandardNewMacro(vtkIMUVirtualSubject);

namespace
{
void AddTruthArray(vtkFieldData* fd, const std::string& name, const double* values, int n,
  const char* const* componentNames)
{
  vtkNew<vtkDoubleArray> a;
  a->SetName(name.c_str());
  a->SetNumberOfComponents(n);
  a->SetNumberOfTuples(1);
  for (int c = 0; c < n; ++c)
  {
    a->SetComponent(0, c, values[c]);
    if (componentNames)
    {
      a->SetComponentName(c, componentNames[c]);
    }
  }
  fd->AddArray(a);
}
}

vtkIMUVirtualSubject::vtkIMUVirtualSubject()
{
  this->SetNumberOfInputPorts(0);
  this->SetNumberOfOutputPorts(5);
}

int vtkIMUVirtualSubject::RequestInformation(
  vtkInformation*, vtkInformationVector**, vtkInformationVector*)
{
  // The tables hold the whole trial (time is a column, not pipeline time):
  // nothing to advertise.
  return 1;
}

int vtkIMUVirtualSubject::RequestData(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  imu::sim::Options o;
  o.task = static_cast<imu::sim::Task>(this->Task);
  o.repetitions = this->Repetitions;
  o.speed = this->Speed;
  o.seed = static_cast<unsigned int>(this->RandomSeed);
  o.samplingRate = this->SamplingRate;
  o.headingDeg = this->HeadingDeg;
  o.includeHead = this->IncludeHead;
  o.amplitudeVariation = this->AmplitudeVariation;
  o.timingVariation = this->TimingVariation;
  o.naturalMotion = this->NaturalMotion;
  o.calibration.stillBefore = this->CalibrationStillBefore;
  o.calibration.rotation = this->CalibrationRotation;
  o.calibration.stillAfter = this->CalibrationStillAfter;
  o.misalignmentDeg = this->MountingMisalignment;
  o.placement = static_cast<imu::sim::Placement>(this->Placement);
  o.placementTiltDeg = this->PlacementTilt;
  o.softTissueDeg = this->SoftTissue;
  o.tPose = this->TPose;
  o.body.height = this->BodyHeight;
  o.body.pelvisWidth = this->PelvisWidth;
  o.body.trunk = this->TrunkLength;
  o.body.shoulder = this->ShoulderLength;
  o.body.upperArm = this->UpperArmLength;
  o.body.forearm = this->ForearmLength;
  o.body.hand = this->HandLength;
  o.body.thigh = this->ThighLength;
  o.body.shank = this->ShankLength;
  o.body.foot = this->FootLength;
  o.body.head = this->HeadLength;
  auto& e = o.errors;
  e.ideal = this->IdealSensors;
  e.gyroNoiseDensity = this->GyroNoiseDensity;
  e.gyroBiasStd = this->GyroBiasStd;
  e.gyroBiasRandomWalk = this->GyroBiasRandomWalk;
  e.gyroFullScale = this->GyroFullScale;
  e.gyroLSB = this->GyroLSB;
  e.accelNoiseDensity = this->AccelNoiseDensity;
  e.accelBiasStd = this->AccelBiasStd;
  e.accelFullScale = this->AccelFullScale;
  e.accelLSB = this->AccelLSB;
  e.magHardIronStd = this->MagHardIronStd;
  e.magSoftIronStd = this->MagSoftIronStd;
  e.magNoiseStd = this->MagNoiseStd;
  e.magFullScale = this->MagFullScale;
  e.magLSB = this->MagLSB;
  auto& m = o.magnetic;
  m.horizontal = this->MagneticFieldHorizontal;
  m.inclinationDeg = this->MagneticInclination;
  m.declinationDeg = this->MagneticDeclination;
  m.disturbance = Eigen::Vector3d(this->MagDisturbance);
  m.disturbanceCentre = Eigen::Vector3d(this->MagDisturbanceCenter);
  m.disturbanceRadius = this->MagDisturbanceRadius;
  m.disturbanceStart = this->MagDisturbanceStart;
  m.disturbanceEnd = this->MagDisturbanceEnd;
  m.floorDisturbance = Eigen::Vector3d(this->MagFloorDisturbance);
  m.floorDisturbanceHeight = this->MagFloorDisturbanceHeight;
  o.markers.rate = this->MarkerRate;
  o.markers.noiseStd = this->MarkerNoiseStd;
  o.markers.gapRate = this->MarkerGapRate;
  o.markers.gapMeanLength = this->MarkerGapMeanLength;

  imu::sim::Result r;
  try
  {
    r = imu::sim::simulate(o,
      [this](double f)
      {
        this->UpdateProgress(f);
        return !this->GetAbortExecute();
      });
  }
  catch (const std::exception& ex)
  {
    vtkErrorMacro(<< ex.what());
    return 0;
  }

  vtkTable* outputs[5];
  for (int p = 0; p < 5; ++p)
  {
    outputs[p] = vtkTable::GetData(outputVector, p);
    if (!outputs[p])
    {
      vtkErrorMacro(<< "Output port " << p << " has no vtkTable.");
      return 0;
    }
  }
  vtkIMUTableConversion::ToVTK(r.imu, outputs[IMU]);
  vtkIMUTableConversion::ToVTK(r.orientation, outputs[Orientation]);
  vtkIMUTableConversion::ToVTK(r.jointAngles, outputs[JointAngles]);
  vtkIMUTableConversion::ToVTK(r.markers, outputs[Markers]);
  vtkIMUTableConversion::ToVTK(r.jointCentres, outputs[JointCentres]);

  // The true per-sensor errors, for testing calibrations against them.
  static const char* const xyz[] = { "x", "y", "z" };
  static const char* const wxyz[] = { "w", "x", "y", "z" };
  vtkFieldData* fd = outputs[IMU]->GetFieldData();
  for (const auto& t : r.truth)
  {
    AddTruthArray(fd, t.point + "_GYRO_BIAS", t.gyroBias.data(), 3, xyz);
    AddTruthArray(fd, t.point + "_ACCEL_BIAS", t.accelBias.data(), 3, xyz);
    AddTruthArray(fd, t.point + "_MAGN_HARDIRON", t.magHardIron.data(), 3, xyz);
    double s[9];
    for (int i = 0; i < 3; ++i)
    {
      for (int j = 0; j < 3; ++j)
      {
        s[3 * i + j] = t.magSoftIron(i, j);
      }
    }
    AddTruthArray(fd, t.point + "_MAGN_SOFTIRON", s, 9, nullptr);
    const double q[4] = { t.misalignment.w(), t.misalignment.x(), t.misalignment.y(),
      t.misalignment.z() };
    AddTruthArray(fd, t.point + "_MOUNTING_MISALIGNMENT", q, 4, wxyz);
  }
  AddTruthArray(fd, "MagneticFieldEarth", r.earthField.data(), 3, xyz);
  return 1;
}

void vtkIMUVirtualSubject::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Task: " << this->Task << "\n";
  os << indent << "Repetitions: " << this->Repetitions << "\n";
  os << indent << "Speed: " << this->Speed << "\n";
  os << indent << "RandomSeed: " << this->RandomSeed << "\n";
  os << indent << "SamplingRate: " << this->SamplingRate << "\n";
  os << indent << "HeadingDeg: " << this->HeadingDeg << "\n";
  os << indent << "IncludeHead: " << this->IncludeHead << "\n";
  os << indent << "AmplitudeVariation: " << this->AmplitudeVariation << "\n";
  os << indent << "TimingVariation: " << this->TimingVariation << "\n";
  os << indent << "NaturalMotion: " << this->NaturalMotion << "\n";
  os << indent << "CalibrationStillBefore: " << this->CalibrationStillBefore << "\n";
  os << indent << "CalibrationRotation: " << this->CalibrationRotation << "\n";
  os << indent << "CalibrationStillAfter: " << this->CalibrationStillAfter << "\n";
  os << indent << "BodyHeight: " << this->BodyHeight << "\n";
  os << indent << "PelvisWidth: " << this->PelvisWidth << "\n";
  os << indent << "TrunkLength: " << this->TrunkLength << "\n";
  os << indent << "ShoulderLength: " << this->ShoulderLength << "\n";
  os << indent << "UpperArmLength: " << this->UpperArmLength << "\n";
  os << indent << "ForearmLength: " << this->ForearmLength << "\n";
  os << indent << "HandLength: " << this->HandLength << "\n";
  os << indent << "ThighLength: " << this->ThighLength << "\n";
  os << indent << "ShankLength: " << this->ShankLength << "\n";
  os << indent << "FootLength: " << this->FootLength << "\n";
  os << indent << "HeadLength: " << this->HeadLength << "\n";
  os << indent << "IdealSensors: " << this->IdealSensors << "\n";
  os << indent << "MountingMisalignment: " << this->MountingMisalignment << "\n";
  os << indent << "Placement: " << this->Placement << " ("
     << imu::sim::placementName(static_cast<imu::sim::Placement>(this->Placement)) << ")\n";
  os << indent << "PlacementTilt: " << this->PlacementTilt << "\n";
  os << indent << "SoftTissue: " << this->SoftTissue << "\n";
  os << indent << "TPose: " << this->TPose << "\n";
  os << indent << "GyroNoiseDensity: " << this->GyroNoiseDensity << "\n";
  os << indent << "GyroBiasStd: " << this->GyroBiasStd << "\n";
  os << indent << "GyroBiasRandomWalk: " << this->GyroBiasRandomWalk << "\n";
  os << indent << "GyroFullScale: " << this->GyroFullScale << "\n";
  os << indent << "GyroLSB: " << this->GyroLSB << "\n";
  os << indent << "AccelNoiseDensity: " << this->AccelNoiseDensity << "\n";
  os << indent << "AccelBiasStd: " << this->AccelBiasStd << "\n";
  os << indent << "AccelFullScale: " << this->AccelFullScale << "\n";
  os << indent << "AccelLSB: " << this->AccelLSB << "\n";
  os << indent << "MagHardIronStd: " << this->MagHardIronStd << "\n";
  os << indent << "MagSoftIronStd: " << this->MagSoftIronStd << "\n";
  os << indent << "MagNoiseStd: " << this->MagNoiseStd << "\n";
  os << indent << "MagFullScale: " << this->MagFullScale << "\n";
  os << indent << "MagLSB: " << this->MagLSB << "\n";
  os << indent << "MagneticFieldHorizontal: " << this->MagneticFieldHorizontal << "\n";
  os << indent << "MagneticInclination: " << this->MagneticInclination << "\n";
  os << indent << "MagneticDeclination: " << this->MagneticDeclination << "\n";
  os << indent << "MagDisturbance: " << this->MagDisturbance[0] << " " << this->MagDisturbance[1]
     << " " << this->MagDisturbance[2] << "\n";
  os << indent << "MagDisturbanceCenter: " << this->MagDisturbanceCenter[0] << " "
     << this->MagDisturbanceCenter[1] << " " << this->MagDisturbanceCenter[2] << "\n";
  os << indent << "MagDisturbanceRadius: " << this->MagDisturbanceRadius << "\n";
  os << indent << "MagDisturbanceStart: " << this->MagDisturbanceStart << "\n";
  os << indent << "MagDisturbanceEnd: " << this->MagDisturbanceEnd << "\n";
  os << indent << "MagFloorDisturbance: " << this->MagFloorDisturbance[0] << " "
     << this->MagFloorDisturbance[1] << " " << this->MagFloorDisturbance[2] << "\n";
  os << indent << "MagFloorDisturbanceHeight: " << this->MagFloorDisturbanceHeight << "\n";
  os << indent << "MarkerRate: " << this->MarkerRate << "\n";
  os << indent << "MarkerNoiseStd: " << this->MarkerNoiseStd << "\n";
  os << indent << "MarkerGapRate: " << this->MarkerGapRate << "\n";
  os << indent << "MarkerGapMeanLength: " << this->MarkerGapMeanLength << "\n";
}
