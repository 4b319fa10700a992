// SPDX-License-Identifier: BSD-3-Clause
#include "vtkIMUSkeleton.h"
#include "imu/base/LiveFields.h"

#include "vtkIMULiveWindow.h"
#include "vtkIMUTableConversion.h"

#include "imu/body/Skeleton.h"
#include "imu/base/LiveWindow.h"
#include "imu/body/SkeletonStream.h"
#include "imu/base/TimeSeries.h"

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

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <vector>

vtkStandardNewMacro(vtkIMUSkeleton);

bool vtkIMUSkeleton::IsMainPrimaryAngle(const char* joint, const char* component)
{
  return joint && component && imu::body::isMainPrimaryAngle(joint, component);
}

int vtkIMUSkeleton::GetNumberOfSegments()
{
  return imu::body::SegmentCount;
}

std::string vtkIMUSkeleton::GetSegmentName(int segment)
{
  return segment >= 0 && segment < imu::body::SegmentCount
    ? imu::skeleton::segmentName(static_cast<imu::body::Segment>(segment))
    : std::string();
}

namespace
{
vtkNew<vtkDoubleArray> MakeArray(const char* name, int comps)
{
  vtkNew<vtkDoubleArray> a;
  a->SetName(name);
  a->SetNumberOfComponents(comps);
  return a;
}

/// The first `rows` rows of a table (time and every signal).
imu::SignalTable FirstRows(const imu::SignalTable& t, std::size_t rows)
{
  imu::SignalTable out = t;
  out.time.resize(rows);
  for (auto& sig : out.signals)
  {
    sig.values.resize(rows * sig.componentNames.size());
  }
  return out;
}

void FillFigure(const imu::skeleton::Figure& f, const imu::body::SegmentLengths& L,
  const std::vector<imu::skeleton::SegmentCalibration>& mounting, vtkPolyData* output);

}

/// The state of the live path (see the class documentation).
struct vtkIMUSkeleton::vtkInternals
{
  vtkIMULiveWindow Live;
  std::unique_ptr<imu::stream::SkeletonStream> Stream; ///< the session's calibration
  std::string CalibratedSession, CalibratedKey;
  long long CalibratedAt = 0;                  ///< session sample of the calibrating window's row 0
  std::map<std::string, std::string> Metadata; ///< of the joint-angle table
  std::vector<double> PreviousAngles;          ///< the previous output: rows x angleWidth
  std::vector<double> PreviousQuats;           ///< rows x SegmentCount x 4
  void Clear()
  {
    this->Live.Clear();
    this->Stream.reset();
    this->CalibratedSession.clear();
    this->CalibratedKey.clear();
    this->PreviousAngles.clear();
    this->PreviousQuats.clear();
  }
};

vtkIMUSkeleton::vtkIMUSkeleton()
  : Internals(new vtkInternals)
{
  this->SetNumberOfInputPorts(1);
  this->SetNumberOfOutputPorts(3);
  this->JointAngles = vtkTable::New();
  this->JointCentres = vtkTable::New();
  this->BuiltColumns = vtkTable::New();
}

vtkIMUSkeleton::~vtkIMUSkeleton()
{
  this->JointAngles->Delete();
  this->JointCentres->Delete();
  this->BuiltColumns->Delete();
  delete this->Internals;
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
  os << indent << "ReferenceWindow: " << this->ReferenceWindow[0] << ", "
     << this->ReferenceWindow[1] << "\n";
  os << indent << "ReferenceTolerance: " << this->ReferenceTolerance << "\n";
  os << indent << "ReferencePose: " << this->ReferencePose << "\n";
  os << indent << "ReferenceHeading: " << this->ReferenceHeading << "\n";
  os << indent << "EstimateHeading: " << this->EstimateHeading << "\n";
  os << indent << "Root: " << this->Root << "\n";
  os << indent << "ShoulderSequence: " << this->ShoulderSequence << "\n";
  os << indent << "IncludeHead: " << this->IncludeHead << "\n";
  os << indent << "MaximumTimeSteps: " << this->MaximumTimeSteps << "\n";
  os << indent << "FunctionalKneeAxis: " << this->FunctionalKneeAxis << "\n";
  os << indent << "KneeAxisWindow: " << this->KneeAxisWindow[0] << ", " << this->KneeAxisWindow[1]
     << "\n";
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

void vtkIMUSkeleton::FillOptions(const imu::SignalTable& table, imu::skeleton::Options& o)
{
  namespace sk = imu::skeleton;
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
  if (this->ReferenceWindow[1] > this->ReferenceWindow[0])
  {
    o.referenceStart = this->ReferenceWindow[0];
    o.referenceEnd = this->ReferenceWindow[1];
  }
  else
  {
    // Detected: the first still second of the trial.
    o.referenceStart = o.referenceEnd = std::numeric_limits<double>::quiet_NaN();
  }
  o.referenceToleranceDeg = this->ReferenceTolerance;
  o.referencePose = static_cast<sk::ReferencePose>(this->ReferencePose);
  o.referenceHeadingDeg =
    (this->EstimateHeading &&
      (this->Mounting == MOUNTING_NPOSE || this->Mounting == MOUNTING_FUNCTIONAL))
    ? std::numeric_limits<double>::quiet_NaN()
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
}

namespace
{
/// Points IMUOrientationFusion fused without their magnetometer while others used theirs
/// (its MagnetometerUse field data: point, "used: ..." / "not used: ..."): their headings
/// are their own, not the shared earth frame's.
std::vector<std::string> OwnHeadingPoints(vtkTable* input)
{
  std::vector<std::string> own;
  auto* use = vtkStringArray::SafeDownCast(
    input ? input->GetFieldData()->GetAbstractArray("MagnetometerUse") : nullptr);
  if (!use || use->GetNumberOfComponents() != 2)
  {
    return own;
  }
  bool anyUsed = false;
  for (vtkIdType i = 0; i < use->GetNumberOfTuples(); ++i)
  {
    const std::string decision = use->GetValue(2 * i + 1);
    if (decision.rfind("not used", 0) == 0)
    {
      own.push_back(use->GetValue(2 * i));
    }
    else
    {
      anyUsed = true;
    }
  }
  return anyUsed ? own : std::vector<std::string>{};
}

/// Live, with a detected reference window: the session time (s) the calibration waits for,
/// so the window holds the still start and the first movements (the default live window
/// is 10 s long; a shorter one has lost the start by then: no still pose, the thesis's
/// mounting with a warning).
constexpr double LiveDetectionSeconds = 8.0;

/// What the calibration found, in the joint-angle table's field data: the facing, the
/// reference window used, per segment the mounting, the motion in the window and (the
/// functional mounting) how its axes were found and the fit's residual, and every note
/// and warning as lines.
void WriteCalibrationFields(vtkFieldData* fd, const imu::skeleton::Skeleton& model)
{
  namespace sk = imu::skeleton;
  // The measures and the mapping in use (a length left at 0 resolved from the height, a
  // subject file applied): "<Property>Used" in m, and "MappingUsed" ("segment=point,...", a
  // segment without sensor left out), shown by the panel's body and sensor tables.
  const imu::body::SegmentLengths& L = model.options().lengths;
  const std::pair<const char*, double> used[] = { { "BodyHeightUsed", L.height },
    { "AnkleHeightUsed", L.ankleHeight }, { "PelvisWidthUsed", L.pelvisWidth },
    { "TrunkLengthUsed", L.trunk }, { "ShoulderLengthUsed", L.shoulder },
    { "UpperArmLengthUsed", L.upperArm }, { "ForearmLengthUsed", L.forearm },
    { "HandLengthUsed", L.hand }, { "ThighLengthUsed", L.thigh }, { "ShankLengthUsed", L.shank },
    { "FootLengthUsed", L.foot }, { "HeadLengthUsed", L.head } };
  for (const auto& u : used)
  {
    vtkIMUTableConversion::AddFieldDoubles(fd, u.first, &u.second, 1);
  }
  std::string mapping;
  for (int s = 0; s < imu::body::SegmentCount; ++s)
  {
    const std::string& point = model.options().mapping[s];
    if (!point.empty())
    {
      mapping += (mapping.empty() ? "" : ",") +
        sk::segmentName(static_cast<imu::body::Segment>(s)) + "=" + point;
    }
  }
  vtkNew<vtkStringArray> mappingUsed;
  mappingUsed->SetName("MappingUsed");
  mappingUsed->InsertNextValue(mapping);
  fd->AddArray(mappingUsed);
  const double heading = model.referenceHeadingDeg();
  vtkIMUTableConversion::AddFieldDoubles(fd, "ReferenceHeading", &heading, 1);
  const double window[2] = { model.referenceStart(), model.referenceEnd() };
  vtkIMUTableConversion::AddFieldDoubles(fd, "ReferenceWindowUsed", window, 2);
  for (const auto& c : model.calibration())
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
    vtkIMUTableConversion::AddFieldDoubles(fd, p + "SENSOR_TO_SEGMENT", m9, 9);
    vtkIMUTableConversion::AddFieldDoubles(fd, p + "REFERENCE_MOTION", &c.referenceMotionDeg, 1);
    if (!c.method.empty())
    {
      vtkIMUTableConversion::SetFieldString(fd, p + "CALIBRATION", c.method);
      vtkIMUTableConversion::AddFieldDoubles(fd, p + "FIT_RESIDUAL", &c.fitResidualRadS, 1);
    }
  }
  auto lines = [](const std::vector<std::string>& v)
  {
    std::string out;
    for (const auto& l : v)
    {
      out += (out.empty() ? "" : "\n") + l;
    }
    return out;
  };
  vtkIMUTableConversion::SetFieldString(fd, "CalibrationNotes", lines(model.notes()));
  vtkIMUTableConversion::SetFieldString(fd, "CalibrationWarnings", lines(model.warnings()));
}
} // namespace

std::string vtkIMUSkeleton::PropertyKey()
{
  std::ostringstream k;
  k.precision(17);
  k << this->BodyHeight << "/" << this->AnkleHeight << "/" << this->PelvisWidth << "/"
    << this->TrunkLength << "/" << this->ShoulderLength << "/" << this->UpperArmLength << "/"
    << this->ForearmLength << "/" << this->HandLength << "/" << this->ThighLength << "/"
    << this->ShankLength << "/" << this->FootLength << "/" << this->HeadLength << "/"
    << this->SubjectFile << "/" << this->Mapping << "/" << this->MappingFile << "/"
    << this->Mounting << "/" << this->ReferenceWindow[0] << "/" << this->ReferenceWindow[1] << "/"
    << this->ReferenceTolerance << "/" << this->ReferencePose << "/" << this->ReferenceHeading
    << "/" << this->EstimateHeading << "/" << this->Root << "/" << this->ShoulderSequence << "/"
    << this->IncludeHead << "/" << this->FunctionalKneeAxis << "/" << this->KneeAxisWindow[0] << "/"
    << this->KneeAxisWindow[1] << "/" << this->KneeAxisMinimumRange << "/" << this->KneeAxisLowPass;
  return k.str();
}

std::string vtkIMUSkeleton::Build(vtkTable* input)
{
  auto columnPointers = [](vtkTable* t)
  {
    std::vector<const void*> p;
    for (vtkIdType k = 0; k < t->GetNumberOfColumns(); ++k)
    {
      auto* a = vtkDoubleArray::SafeDownCast(t->GetColumn(k)); // the lent kind (FromVTKBorrowed)
      p.push_back(a ? a->GetPointer(0) : nullptr);
    }
    return p;
  };
  if (this->Model && input == this->BuiltInput && input->GetMTime() == this->BuiltInputMTime &&
    this->GetMTime() == this->BuiltSelfMTime && columnPointers(input) == this->BuiltPointers)
  {
    return this->BuildError;
  }
  this->Model.reset();
  // The model keeps reading the lent orientations: hold those columns (the same arrays),
  // not the rest of the input, which a pipeline that releases its data may then free.
  this->BuiltColumns->Initialize();
  for (vtkIdType k = 0; k < input->GetNumberOfColumns(); ++k)
  {
    const char* name = input->GetColumnName(k);
    const std::size_t len = name ? std::strlen(name) : 0;
    if (len > 5 && std::strcmp(name + len - 5, "_ORNT") == 0)
    {
      this->BuiltColumns->AddColumn(input->GetColumn(k));
    }
  }
  this->BuiltPointers = columnPointers(input);
  this->JointAngles->Initialize();
  this->JointCentres->Initialize();
  this->JointCentresMade = false;
  this->BuiltInput = input;
  this->BuiltInputMTime = input->GetMTime();
  this->BuiltSelfMTime = this->GetMTime();
  this->BuildError.clear();

  // The signals the model reads (orientations; gyroscopes and accelerometers for the
  // calibrations), lent from the input's arrays for the time of the build.
  imu::SignalTable table;
  std::string error;
  if (!vtkIMUTableConversion::FromVTKBorrowed(input, table, error, { "ORNT", "GYRO", "ACCEL" }))
  {
    return this->BuildError = error;
  }
  try
  {
    namespace sk = imu::skeleton;
    sk::Options o;
    this->FillOptions(table, o);
    o.ownHeadingPoints = OwnHeadingPoints(input);
    this->Model =
      std::make_unique<sk::Skeleton>(o, table, [this](double f) { this->UpdateProgress(0.7 * f); });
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
    vtkIMUTableConversion::ToVTK(std::move(angles), this->JointAngles);
    this->UpdateProgress(0.9);
    WriteCalibrationFields(this->JointAngles->GetFieldData(), *this->Model);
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
  vtkInformation* centreInfo = outputVector->GetInformationObject(2);
  centreInfo->Remove(vtkStreamingDemandDrivenPipeline::TIME_STEPS());
  centreInfo->Remove(vtkStreamingDemandDrivenPipeline::TIME_RANGE());
  // Time lives in the data (the time column), so the input is brought up to
  // date here; it does not depend on the requested time (RequestUpdateExtent).
  int producerPort = 0;
  vtkAlgorithm* producer = this->GetInputAlgorithm(0, 0, producerPort);
  if (producer)
  {
    producer->Update(producerPort);
  }
  vtkTable* table = vtkTable::GetData(inputVector[0]->GetInformationObject(0));
  if (table)
  {
    // A live window: the figure follows the newest row, no time is advertised.
    vtkIMULiveWindow probe;
    try
    {
      if (probe.Read(table) == vtkIMULiveWindow::Input::Live)
      {
        return 1;
      }
    }
    catch (const std::invalid_argument&)
    {
      return 1; // RequestData reports the problem
    }
  }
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
  vtkIMUTableConversion::SetTimeInformation(
    outInfo, t.data(), static_cast<vtkIdType>(t.size()), this->MaximumTimeSteps);
  return 1;
}

vtkTypeBool vtkIMUSkeleton::ProcessRequest(
  vtkInformation* request, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  if (request->Has(vtkDemandDrivenPipeline::REQUEST_DATA_NOT_GENERATED()))
  {
    // The joint centres are made for a request of port 2 (or the whole filter, -1), and
    // passed on once made; a request of the figure or the angles alone leaves them out.
    const int port = request->Has(vtkDemandDrivenPipeline::FROM_OUTPUT_PORT())
      ? request->Get(vtkDemandDrivenPipeline::FROM_OUTPUT_PORT())
      : -1;
    if (port >= 0 && port != 2 && !this->JointCentresMade)
    {
      outputVector->GetInformationObject(2)->Set(vtkDemandDrivenPipeline::DATA_NOT_GENERATED(), 1);
    }
    return 1;
  }
  return this->Superclass::ProcessRequest(request, inputVector, outputVector);
}

int vtkIMUSkeleton::RequestUpdateExtent(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector*)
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
  vtkTable* centres = vtkTable::GetData(outputVector, 2);
  if (!input || !output || !angles || !centres)
  {
    vtkErrorMacro(<< "missing input table or outputs");
    return 0;
  }
  // Port 2 is filled below when it is asked for (see ProcessRequest); otherwise it is not
  // generated and left as it is.
  const bool makeCentres =
    !outputVector->GetInformationObject(2)->Get(vtkDemandDrivenPipeline::DATA_NOT_GENERATED());
  if (makeCentres)
  {
    centres->Initialize(); // a recorded trial fills it below; live and idle leave it empty
  }
  if (vtkIMUTableConversion::IsIdleLiveTable(input))
  {
    // A station without a session: no figure, and an idle angle table that
    // the stages after this one pass on in turn.
    this->Internals->Clear();
    output->Initialize();
    angles->ShallowCopy(input);
    return 1;
  }
  bool live = false;
  try
  {
    live = this->Internals->Live.Read(input) == vtkIMULiveWindow::Input::Live;
  }
  catch (const std::invalid_argument& e)
  {
    this->Internals->Clear();
    vtkErrorMacro(<< e.what());
    return 0;
  }
  if (live)
  {
    return this->RequestLive(input, output, angles);
  }
  this->Internals->Clear(); // a recorded table: no live state kept
  const std::string error = this->Build(input);
  if (!error.empty())
  {
    vtkErrorMacro(<< error);
    return 0;
  }
  angles->ShallowCopy(this->JointAngles);
  if (makeCentres)
  {
    if (!this->JointCentresMade)
    {
      vtkIMUTableConversion::ToVTK(this->Model->jointCentres(), this->JointCentres);
      this->JointCentresMade = true;
    }
    centres->ShallowCopy(this->JointCentres);
  }

  const auto& times = this->Model->time();
  double when = times.front();
  if (outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP()))
  {
    when = outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP());
  }
  FillFigure(this->Model->figureAt(when), this->Model->options().lengths,
    this->Model->calibration(), output);
  output->GetInformation()->Set(vtkDataObject::DATA_TIME_STEP(), when);
  this->UpdateProgress(1.0);
  return 1;
}

namespace
{
/// The stick figure as polydata (points, lines and their arrays, see the class documentation).
void FillFigure(const imu::skeleton::Figure& f, const imu::body::SegmentLengths& L,
  const std::vector<imu::skeleton::SegmentCalibration>& mounting, vtkPolyData* output)
{
  namespace body = imu::body;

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
  auto putFrame = [](const Eigen::Matrix3d& R, vtkDoubleArray* q, vtkDoubleArray* x,
                    vtkDoubleArray* y, vtkDoubleArray* z)
  {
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
  // The sensor's axes in the figure's frame (segment-to-earth times the sensor-to-segment
  // mounting the calibration found), for axes glyphs at the segment's centre; has_sensor 0
  // (and the segment's own axes) where no sensor is mapped.
  auto sx = MakeArray("sensor_axis_x", 3);
  auto sy = MakeArray("sensor_axis_y", 3);
  auto sz = MakeArray("sensor_axis_z", 3);
  vtkNew<vtkIntArray> hasSensor;
  hasSensor->SetName("has_sensor");
  std::array<const imu::skeleton::SegmentCalibration*, body::SegmentCount> mountOf{};
  for (const auto& m : mounting)
  {
    if (m.segment >= 0 && m.segment < body::SegmentCount)
    {
      mountOf[m.segment] = &m;
    }
  }
  const double lengthOf[body::SegmentCount] = { L.pelvisWidth, L.trunk, L.shoulder, L.shoulder,
    L.upperArm, L.upperArm, L.forearm, L.forearm, L.hand, L.hand, L.thigh, L.thigh, L.shank,
    L.shank, L.foot, L.foot, L.head };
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
    const Eigen::Matrix3d S =
      mountOf[s] ? Eigen::Matrix3d(f.R[s] * mountOf[s]->sensorToSegment) : f.R[s];
    sx->InsertNextTuple(S.col(0).data());
    sy->InsertNextTuple(S.col(1).data());
    sz->InsertNextTuple(S.col(2).data());
    hasSensor->InsertNextValue(mountOf[s] ? 1 : 0);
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
  cd->AddArray(sx);
  cd->AddArray(sy);
  cd->AddArray(sz);
  cd->AddArray(hasSensor);
}
} // namespace

int vtkIMUSkeleton::RequestLive(vtkTable* input, vtkPolyData* output, vtkTable* angles)
{
  namespace sk = imu::skeleton;
  namespace body = imu::body;
  vtkInternals& in = *this->Internals;
  const imu::stream::LiveWindow& window = in.Live.Window();
  imu::SignalTable table;
  std::string error;
  if (!vtkIMUTableConversion::FromVTK(input, table, error))
  {
    in.Clear();
    vtkErrorMacro(<< error);
    return 0;
  }
  std::string key = this->PropertyKey();
  for (const auto& sig : table.signals)
  {
    if (sig.type == "ORNT")
    {
      key += "/" + sig.point;
    }
  }
  const imu::stream::UpdatePlan plan = in.Live.Plan(key, table.time.data());
  if (plan.reset)
  {
    in.PreviousAngles.clear();
    in.PreviousQuats.clear();
    if (window.sessionId != in.CalibratedSession || key != in.CalibratedKey)
    {
      in.Stream.reset(); // a new session or other properties: calibrate again
    }
  }
  const std::size_t rows = window.rows;
  vtkFieldData* inFd = input->GetFieldData();
  auto copyLiveFields = [&](vtkFieldData* fd, std::size_t computed, std::size_t finalRows)
  {
    for (const char* name : { imu::livefield::Stream, imu::livefield::SessionId,
           imu::livefield::FirstSample, imu::livefield::SessionSamples })
    {
      vtkIMUTableConversion::SetFieldString(
        fd, name, vtkIMUTableConversion::FieldString(inFd, name));
    }
    in.Live.WriteProgress(fd, computed, finalRows);
  };
  // Rows whose input is final (an upstream stage may hold the newest back).
  const std::size_t finalRows = std::min(window.finalRows, rows);

  // The calibration, once per session, when the window holds the reference window.
  const double refStart = this->ReferenceWindow[0], refEnd = this->ReferenceWindow[1];
  if (!in.Stream)
  {
    const double t0 = finalRows > 0 ? table.time.front() : 0.0;
    const double t1 = finalRows > 0 ? table.time[finalRows - 1] : -1.0;
    // The thesis's mounting uses no data: calibrated with the first window.
    const bool needsReference = this->Mounting != MOUNTING_THESIS;
    // A detected reference window (end not after start): calibrate once the session has
    // run LiveDetectionSeconds (session time), the window then holding its start.
    const bool detect = !(refEnd > refStart);
    const double waitUntil = detect ? LiveDetectionSeconds : refEnd;
    if (finalRows == 0 || (needsReference && t1 < waitUntil))
    {
      // Not yet: nothing is final, every row is computed after the calibration.
      in.Live.Commit(key, 0, table.time.data());
      imu::SignalTable empty;
      empty.time = table.time;
      empty.samplingFrequency = table.samplingFrequency;
      vtkIMUTableConversion::ToVTK(empty, angles);
      copyLiveFields(angles->GetFieldData(), 0, 0);
      vtkIMUTableConversion::SetFieldString(angles->GetFieldData(), "SkeletonLive",
        "waiting for the reference window (until " + std::to_string(waitUntil) +
          " s) to calibrate");
      output->Initialize();
      return 1;
    }
    if (needsReference && !detect && t0 > refStart)
    {
      in.Clear();
      std::ostringstream msg;
      msg << "live session '" << window.sessionId << "': the reference window " << refStart << " - "
          << refEnd << " s is no longer in the live window (" << t0 << " - " << t1
          << " s): the skeleton cannot be calibrated (set ReferenceWindow to a time still to come)";
      vtkErrorMacro(<< msg.str());
      return 0;
    }
    try
    {
      sk::Options o;
      this->FillOptions(table, o);
      o.ownHeadingPoints = OwnHeadingPoints(input);
      in.Stream = std::make_unique<imu::stream::SkeletonStream>(o,
        finalRows < rows ? FirstRows(table, finalRows) : table,
        [this](double f) { this->UpdateProgress(0.5 * f); });
      for (const auto& w : in.Stream->calibrated().warnings())
      {
        vtkWarningMacro(<< w);
      }
      in.Metadata = in.Stream->calibrated().jointAngles().metadata;
      in.Metadata["TrackingSystemName"] = "IMUSkeleton";
      for (const auto& k : in.Stream->calibrated().kneeAxes())
      {
        in.Metadata[k.side < 0 ? "KneeAxisLeft" : "KneeAxisRight"] = k.message;
      }
      in.CalibratedSession = window.sessionId;
      in.CalibratedKey = key;
      in.CalibratedAt = window.firstSample;
    }
    catch (const std::exception& e)
    {
      in.Clear();
      vtkErrorMacro(<< e.what());
      return 0;
    }
  }

  // Cached rows from the previous output, new rows computed.
  const std::size_t width = in.Stream->angleWidth();
  const std::size_t sq = static_cast<std::size_t>(body::SegmentCount) * 4;
  // Rows beyond the final input stay NaN (computed with a later update).
  std::vector<double> A(rows * width, std::numeric_limits<double>::quiet_NaN());
  std::vector<double> Q(rows * sq, std::numeric_limits<double>::quiet_NaN());
  if (plan.cachedRows > 0)
  {
    std::copy(in.PreviousAngles.begin() + plan.cacheOffset * width,
      in.PreviousAngles.begin() + (plan.cacheOffset + plan.cachedRows) * width, A.begin());
    std::copy(in.PreviousQuats.begin() + plan.cacheOffset * sq,
      in.PreviousQuats.begin() + (plan.cacheOffset + plan.cachedRows) * sq, Q.begin());
  }
  try
  {
    in.Stream->process(table, plan.cachedRows, plan.newRows, Q.data() + plan.cachedRows * sq,
      A.data() + plan.cachedRows * width);
  }
  catch (const std::exception& e)
  {
    in.Clear();
    vtkErrorMacro(<< e.what());
    return 0;
  }
  this->UpdateProgress(0.8);

  // Port 1: the joint angles of the window, as the contract.
  imu::SignalTable out;
  out.time = table.time;
  out.samplingFrequency = table.samplingFrequency;
  out.metadata = in.Metadata;
  std::size_t col = 0;
  for (const auto& ch : in.Stream->angleChannels())
  {
    imu::Signal& sig = out.addSignal(ch.point, "JNTANG", "deg", ch.componentNames);
    const std::size_t nc = ch.componentNames.size();
    for (std::size_t i = 0; i < rows; ++i)
    {
      for (std::size_t c = 0; c < nc; ++c)
      {
        sig.values[i * nc + c] = A[i * width + col + c];
      }
    }
    col += nc;
  }
  vtkIMUTableConversion::ToVTK(out, angles);
  vtkFieldData* fd = angles->GetFieldData();
  WriteCalibrationFields(fd, in.Stream->calibrated());
  copyLiveFields(fd, plan.newRows, plan.cachedRows + plan.newRows);
  std::ostringstream what;
  what << "calibrated from the live window starting at session sample " << in.CalibratedAt << "; "
       << plan.newRows << " new rows computed, " << plan.cachedRows << " from the previous update";
  if (plan.reset)
  {
    what << "; rows restarted: " << plan.reason;
  }
  vtkIMUTableConversion::SetFieldString(fd, "SkeletonLive", what.str());

  // Port 0: the figure of the newest computed row.
  const std::size_t done = plan.cachedRows + plan.newRows;
  if (done > 0)
  {
    FillFigure(in.Stream->figure(Q.data() + (done - 1) * sq),
      in.Stream->calibrated().options().lengths, in.Stream->calibrated().calibration(), output);
    output->GetInformation()->Set(vtkDataObject::DATA_TIME_STEP(), table.time[done - 1]);
  }
  else
  {
    output->Initialize();
  }
  in.PreviousAngles.swap(A);
  in.PreviousQuats.swap(Q);
  in.Live.Commit(key, done, table.time.data());
  this->UpdateProgress(1.0);
  return 1;
}
