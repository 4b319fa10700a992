// SPDX-License-Identifier: BSD-3-Clause
#include "vtkIMUSkeleton.h"

#include "vtkIMUTableConversion.h"

#include "imu/Skeleton.h"
#include "imu/TimeSeries.h"

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkStringArray.h"
#include "vtkTable.h"

#include <cmath>
#include <limits>

vtkStandardNewMacro(vtkIMUSkeleton);

namespace
{
vtkNew<vtkDoubleArray> MakeArray(const char* name, int comps)
{
  vtkNew<vtkDoubleArray> a;
  a->SetName(name);
  a->SetNumberOfComponents(comps);
  return a;
}

void AddDoubles(vtkFieldData* fd, const std::string& name, const double* v, int n)
{
  vtkNew<vtkDoubleArray> a;
  a->SetName(name.c_str());
  a->SetNumberOfComponents(n);
  a->SetNumberOfTuples(1);
  for (int i = 0; i < n; ++i)
  {
    a->SetComponent(0, i, v[i]);
  }
  fd->AddArray(a);
}
}

vtkIMUSkeleton::vtkIMUSkeleton()
{
  this->SetNumberOfInputPorts(1);
  this->SetNumberOfOutputPorts(2);
  this->JointAngles = vtkTable::New();
}

vtkIMUSkeleton::~vtkIMUSkeleton()
{
  this->JointAngles->Delete();
}

void vtkIMUSkeleton::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "BodyHeight: " << this->BodyHeight << "\n";
  os << indent << "AnkleHeight: " << this->AnkleHeight << "\n";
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
  os << indent << "SubjectFile: " << this->SubjectFile << "\n";
  os << indent << "Mapping: " << this->Mapping << "\n";
  os << indent << "MappingFile: " << this->MappingFile << "\n";
  os << indent << "Mounting: " << this->Mounting << "\n";
  os << indent << "ReferenceWindow: " << this->ReferenceWindow[0] << ", " << this->ReferenceWindow[1] << "\n";
  os << indent << "ReferenceTolerance: " << this->ReferenceTolerance << "\n";
  os << indent << "ReferenceHeading: " << this->ReferenceHeading << "\n";
  os << indent << "EstimateHeading: " << this->EstimateHeading << "\n";
  os << indent << "Root: " << this->Root << "\n";
  os << indent << "ShoulderSequence: " << this->ShoulderSequence << "\n";
  os << indent << "IncludeHead: " << this->IncludeHead << "\n";
  os << indent << "MaximumTimeSteps: " << this->MaximumTimeSteps << "\n";
  os << indent << "FunctionalKneeAxis: " << this->FunctionalKneeAxis << "\n";
  os << indent << "KneeAxisWindow: " << this->KneeAxisWindow[0] << ", " << this->KneeAxisWindow[1] << "\n";
  os << indent << "KneeAxisMinimumRange: " << this->KneeAxisMinimumRange << "\n";
  os << indent << "KneeAxisLowPass: " << this->KneeAxisLowPass << "\n";
}

int vtkIMUSkeleton::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkTable");
  return 1;
}

int vtkIMUSkeleton::FillOutputPortInformation(int port, vtkInformation* info)
{
  info->Set(vtkDataObject::DATA_TYPE_NAME(), port == 0 ? "vtkPolyData" : "vtkTable");
  return 1;
}

std::string vtkIMUSkeleton::Build(vtkTable* input)
{
  if (this->Model && input == this->BuiltInput && input->GetMTime() == this->BuiltInputMTime &&
    this->GetMTime() == this->BuiltSelfMTime)
  {
    return this->BuildError;
  }
  this->Model.reset();
  this->JointAngles->Initialize();
  this->BuiltInput = input;
  this->BuiltInputMTime = input->GetMTime();
  this->BuiltSelfMTime = this->GetMTime();
  this->BuildError.clear();

  imu::SignalTable table;
  std::string error;
  if (!vtkIMUTableConversion::FromVTK(input, table, error))
  {
    return this->BuildError = error;
  }
  try
  {
    namespace sk = imu::skeleton;
    sk::Options o;
    imu::body::SegmentLengths L;
    L.height = this->BodyHeight;
    L.ankleHeight = this->AnkleHeight;
    L.pelvisWidth = this->PelvisWidth;
    L.trunk = this->TrunkLength;
    L.shoulder = this->ShoulderLength;
    L.upperArm = this->UpperArmLength;
    L.forearm = this->ForearmLength;
    L.hand = this->HandLength;
    L.thigh = this->ThighLength;
    L.shank = this->ShankLength;
    L.foot = this->FootLength;
    L.head = this->HeadLength;
    if (!this->SubjectFile.empty())
    {
      L = sk::loadSubjectFile(this->SubjectFile, L);
    }
    o.lengths = sk::resolveLengths(L);
    std::vector<std::string> points;
    for (const auto& s : table.signals)
    {
      if (s.type == "ORNT")
      {
        points.push_back(s.point);
      }
    }
    o.includeHead = this->IncludeHead;
    o.mapping = sk::defaultMapping(points, o.includeHead);
    if (!this->MappingFile.empty())
    {
      o.mapping = sk::loadMappingFile(this->MappingFile, o.mapping);
    }
    o.mapping = sk::parseMapping(this->Mapping, o.mapping, "property Mapping");
    o.mounting = static_cast<sk::Mounting>(this->Mounting);
    o.referenceStart = this->ReferenceWindow[0];
    o.referenceEnd = this->ReferenceWindow[1];
    o.referenceToleranceDeg = this->ReferenceTolerance;
    o.referenceHeadingDeg =
      (this->EstimateHeading && this->Mounting == MOUNTING_NPOSE) ? std::numeric_limits<double>::quiet_NaN()
                                                                 : this->ReferenceHeading;
    o.root = static_cast<sk::Root>(this->Root);
    o.shoulder = static_cast<sk::ShoulderSequence>(this->ShoulderSequence);
    o.functionalKneeAxis = this->FunctionalKneeAxis;
    if (this->KneeAxisWindow[1] > this->KneeAxisWindow[0])
    {
      o.kneeAxisStart = this->KneeAxisWindow[0];
      o.kneeAxisEnd = this->KneeAxisWindow[1];
    }
    o.kneeAxisMinRangeDeg = this->KneeAxisMinimumRange;
    o.kneeAxisLowPassHz = this->KneeAxisLowPass;
    this->Model = std::make_unique<sk::Skeleton>(o, table, [this](double f) { this->UpdateProgress(0.7 * f); });
    for (const auto& w : this->Model->warnings())
    {
      vtkWarningMacro(<< w);
    }
    imu::SignalTable angles = this->Model->jointAngles();
    angles.metadata["TrackingSystemName"] = "IMUSkeleton";
    for (const auto& k : this->Model->kneeAxes())
    {
      angles.metadata[k.side < 0 ? "KneeAxisLeft" : "KneeAxisRight"] = k.message;
    }
    vtkIMUTableConversion::ToVTK(angles, this->JointAngles);
    this->UpdateProgress(0.9);
    vtkFieldData* fd = this->JointAngles->GetFieldData();
    const double heading = this->Model->referenceHeadingDeg();
    AddDoubles(fd, "ReferenceHeading", &heading, 1);
    for (const auto& c : this->Model->calibration())
    {
      double m9[9];
      for (int r = 0; r < 3; ++r)
      {
        for (int k = 0; k < 3; ++k)
        {
          m9[3 * r + k] = c.sensorToSegment(r, k);
        }
      }
      const std::string p = sk::segmentName(c.segment) + "_";
      AddDoubles(fd, p + "SENSOR_TO_SEGMENT", m9, 9);
      AddDoubles(fd, p + "REFERENCE_MOTION", &c.referenceMotionDeg, 1);
    }
  }
  catch (const std::exception& e)
  {
    this->Model.reset();
    this->JointAngles->Initialize();
    return this->BuildError = e.what();
  }
  return {};
}

int vtkIMUSkeleton::RequestInformation(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  outInfo->Remove(vtkStreamingDemandDrivenPipeline::TIME_STEPS());
  outInfo->Remove(vtkStreamingDemandDrivenPipeline::TIME_RANGE());
  vtkInformation* tableInfo = outputVector->GetInformationObject(1);
  tableInfo->Remove(vtkStreamingDemandDrivenPipeline::TIME_STEPS());
  tableInfo->Remove(vtkStreamingDemandDrivenPipeline::TIME_RANGE());
  // Time lives in the data (the time column), so the input is brought up to
  // date here; it does not depend on the requested time (RequestUpdateExtent).
  int producerPort = 0;
  vtkAlgorithm* producer = this->GetInputAlgorithm(0, 0, producerPort);
  if (producer)
  {
    producer->Update(producerPort);
  }
  vtkTable* table = vtkTable::GetData(inputVector[0]->GetInformationObject(0));
  auto* time = table ? vtkDataArray::SafeDownCast(table->GetColumnByName("time")) : nullptr;
  if (!time || time->GetNumberOfTuples() == 0 || time->GetNumberOfComponents() != 1)
  {
    return 1; // RequestData reports the problem
  }
  std::vector<double> t(static_cast<std::size_t>(time->GetNumberOfTuples()));
  for (std::size_t i = 0; i < t.size(); ++i)
  {
    t[i] = time->GetComponent(static_cast<vtkIdType>(i), 0);
  }
  if (!imu::checkTimeColumn(t).empty())
  {
    return 1;
  }
  const double range[2] = { t.front(), t.back() };
  outInfo->Set(vtkStreamingDemandDrivenPipeline::TIME_RANGE(), range, 2);
  const std::vector<double> steps = imu::decimateTimes(t, static_cast<std::size_t>(this->MaximumTimeSteps));
  if (!steps.empty())
  {
    outInfo->Set(vtkStreamingDemandDrivenPipeline::TIME_STEPS(), steps.data(), static_cast<int>(steps.size()));
  }
  return 1;
}

int vtkIMUSkeleton::RequestUpdateExtent(vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector*)
{
  vtkInformation* inInfo = inputVector[0]->GetInformationObject(0);
  if (inInfo)
  {
    inInfo->Remove(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP());
  }
  return 1;
}

int vtkIMUSkeleton::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkTable* input = vtkTable::GetData(inputVector[0], 0);
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  vtkPolyData* output = vtkPolyData::GetData(outInfo);
  vtkTable* angles = vtkTable::GetData(outputVector, 1);
  if (!input || !output || !angles)
  {
    vtkErrorMacro(<< "missing input table or outputs");
    return 0;
  }
  const std::string error = this->Build(input);
  if (!error.empty())
  {
    vtkErrorMacro(<< error);
    return 0;
  }
  angles->ShallowCopy(this->JointAngles);

  const auto& times = this->Model->time();
  double when = times.front();
  if (outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP()))
  {
    when = outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP());
  }
  namespace body = imu::body;
  const imu::skeleton::Figure f = this->Model->figureAt(when);
  const body::SegmentLengths& L = this->Model->options().lengths;

  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkStringArray> names;
  names->SetName("name");
  vtkNew<vtkIntArray> pointSeg;
  pointSeg->SetName("segment_id");
  auto pq = MakeArray("orientation", 4);
  auto px = MakeArray("axis_x", 3);
  auto py = MakeArray("axis_y", 3);
  auto pz = MakeArray("axis_z", 3);
  pq->SetComponentName(0, "w");
  pq->SetComponentName(1, "x");
  pq->SetComponentName(2, "y");
  pq->SetComponentName(3, "z");
  vtkIdType ids[body::LandmarkCount];
  auto putFrame = [](const Eigen::Matrix3d& R, vtkDoubleArray* q, vtkDoubleArray* x, vtkDoubleArray* y,
                    vtkDoubleArray* z) {
    const Eigen::Quaterniond qq(R);
    const double v[4] = { qq.w(), qq.x(), qq.y(), qq.z() };
    q->InsertNextTuple(v);
    x->InsertNextTuple(R.col(0).data());
    y->InsertNextTuple(R.col(1).data());
    z->InsertNextTuple(R.col(2).data());
  };
  for (int l = 0; l < body::LandmarkCount; ++l)
  {
    ids[l] = -1;
    if (!f.landmarkValid[l])
    {
      continue;
    }
    ids[l] = points->InsertNextPoint(f.landmark[l].data());
    names->InsertNextValue(body::landmarkName(static_cast<body::Landmark>(l)));
    const body::Segment s = imu::skeleton::landmarkSegment(static_cast<body::Landmark>(l));
    pointSeg->InsertNextValue(s);
    const Eigen::Matrix3d R = f.segmentValid[s] ? f.R[s] : Eigen::Matrix3d::Identity();
    putFrame(R, pq, px, py, pz);
  }
  vtkNew<vtkCellArray> lines;
  vtkNew<vtkIntArray> cellSeg;
  cellSeg->SetName("segment_id");
  vtkNew<vtkStringArray> cellName;
  cellName->SetName("segment_name");
  auto cq = MakeArray("orientation", 4);
  auto cx = MakeArray("axis_x", 3);
  auto cy = MakeArray("axis_y", 3);
  auto cz = MakeArray("axis_z", 3);
  auto clen = MakeArray("length", 1);
  const double lengthOf[body::SegmentCount] = { L.pelvisWidth, L.trunk, L.shoulder, L.shoulder, L.upperArm,
    L.upperArm, L.forearm, L.forearm, L.hand, L.hand, L.thigh, L.thigh, L.shank, L.shank, L.foot, L.foot,
    L.head };
  for (int s = 0; s < body::SegmentCount; ++s)
  {
    const auto e = imu::skeleton::segmentEnds(static_cast<body::Segment>(s));
    if (ids[e.first] < 0 || ids[e.second] < 0 || !f.segmentValid[s])
    {
      continue;
    }
    if (s == body::Pelvis)
    {
      const vtkIdType three[3] = { ids[e.first], ids[body::LmPelvis], ids[e.second] };
      lines->InsertNextCell(3, three);
    }
    else
    {
      const vtkIdType two[2] = { ids[e.first], ids[e.second] };
      lines->InsertNextCell(2, two);
    }
    cellSeg->InsertNextValue(s);
    cellName->InsertNextValue(imu::skeleton::segmentName(static_cast<body::Segment>(s)));
    putFrame(f.R[s], cq, cx, cy, cz);
    clen->InsertNextValue(lengthOf[s]);
  }
  output->SetPoints(points);
  output->SetLines(lines);
  vtkPointData* pd = output->GetPointData();
  pd->AddArray(names);
  pd->AddArray(pointSeg);
  pd->AddArray(pq);
  pd->AddArray(px);
  pd->AddArray(py);
  pd->AddArray(pz);
  vtkCellData* cd = output->GetCellData();
  cd->AddArray(cellSeg);
  cd->AddArray(cellName);
  cd->AddArray(cq);
  cd->AddArray(cx);
  cd->AddArray(cy);
  cd->AddArray(cz);
  cd->AddArray(clen);
  output->GetInformation()->Set(vtkDataObject::DATA_TIME_STEP(), when);
  this->UpdateProgress(1.0);
  return 1;
}
