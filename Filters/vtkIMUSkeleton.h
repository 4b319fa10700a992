// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkIMUSkeleton
 * @brief   Stick figure and joint angles from tracked-point orientations.
 *
 * A thin adapter over imu::skeleton (Core/include/imu/body/Skeleton.h documents
 * the body model, mounting and N-pose calibration, chain assembly and the
 * joint-angle conventions).
 *
 * Input: a table of the data contract with `<point>_ORNT` arrays (4 comp.,
 * w,x,y,z, sensor-to-earth) and, for the per-sensor-heading calibration,
 * `<point>_ACCEL`.
 *
 * Output port 0 (vtkPolyData) at UPDATE_TIME_STEP: one point per valid
 * joint or end point (point data `name`, `segment_id`, `orientation` (4 comp.,
 * the quaternion of the segment the point ends), `axis_x`, `axis_y`,
 * `axis_z` (that segment's axes, for glyphs)), one line per segment with a
 * valid chain (cell data `segment_id`, `segment_name`, `orientation`,
 * `axis_x/y/z`, `length`). Time: TIME_RANGE of the time column and at most
 * MaximumTimeSteps TIME_STEPS. Segment orientations are computed once per
 * input or property change; a time request then interpolates (slerp) two rows.
 *
 * Output port 1 (vtkTable): the joint angles over the whole trial: `time`,
 * `<joint>_JNTANG` (3 comp., ISB, deg) and `<joint>_included_JNTANG`
 * (1 comp., thesis eq. 3, deg); field data as the contract.
 *
 * Output port 2 (vtkTable): the joint centres over the whole trial: `time` and
 * `<landmark>_POS` (3 comp., m, earth frame; the figure's points), e.g. for
 * IMUOpticalOverlay; empty for a live stream. It is the largest output (about 120
 * values per row), so it is made only when this port is asked for (an update of
 * port 2, a filter or view connected to it; DATA_NOT_GENERATED otherwise) and then
 * kept until the input or a property changes.
 *
 * Memory: the input's ORNT, GYRO and ACCEL arrays are read in place (lent, not
 * copied); the filter keeps the segment orientations of every row (17 x 4 doubles per
 * row), the joint-angle table it outputs and, once asked for, the joint centres. A
 * new time on port 0 costs the interpolation of one row (the tables are not
 * recomputed).
 *
 * With FunctionalKneeAxis the JointAngles field data also holds, per leg,
 * `KneeAxisLeft` / `KneeAxisRight`: what the knee-axis calibration did (axes,
 * residual, rotation applied, sign rule), and the `*_SENSOR_TO_SEGMENT`
 * matrices are the corrected ones.
 *
 * Live stream (field-data string `LiveStream` = "1" with the live table
 * contract's LiveSessionId, LiveFirstSample, LiveSessionSamples): the input is
 * a window of a session that moves forward, and the skeleton is incremental
 * (imu::stream::SkeletonStream). The calibration (mounting, heading, knee
 * axes) is done once per session and then kept: with an N-pose mounting as
 * soon as the window holds the whole ReferenceWindow (session time), from the
 * rows of that window (until then the joint angles are NaN and the figure
 * empty); with the thesis's mounting (no data needed) at the first update. Segment
 * orientations and joint angles are computed only for the rows new since the
 * last update; port 1 is then the joint angles of the window (rows computed
 * before come from the previous output), with the live fields of the input
 * and `LiveProcessedSamples` (rows computed in this update); port 0 is the
 * figure of the newest row (no time steps are advertised for a live input).
 * Rows at or after the input's `LiveFinalSamples` (not computed upstream
 * yet, e.g. online VQF before its first step) are NaN and computed with a
 * later update (the output's LiveFinalSamples passes the bound on); the
 * calibration uses final rows only.
 * The rows are restarted (recomputed for the whole window) on a window that
 * moved backwards or skipped unprocessed samples; a new session or changed
 * properties or points also recalibrate. If the ReferenceWindow has left the
 * live window before the calibration could be done, that is an error. With
 * FunctionalKneeAxis the knee-axis fit sees the rows of the calibrating window
 * only.
 *
 * Problems: a segment without a mapped sensor gives a warning naming it (its
 * chain stops); a reference window in which the subject moves a warning with
 * the rotation; negative lengths, an unreadable subject or mapping file, a
 * mapped point without ORNT or a bad time column an error (empty outputs).
 */
#ifndef vtkIMUSkeleton_h
#define vtkIMUSkeleton_h

#include "IMUFiltersModule.h" // for export macro
#include "vtkPolyDataAlgorithm.h"

#include <memory>
#include <vector> // for BuiltPointers
#include <string>

namespace imu
{
struct SignalTable;
namespace skeleton
{
class Skeleton;
struct Options;
}
}
class vtkTable;

class IMUFILTERS_EXPORT vtkIMUSkeleton : public vtkPolyDataAlgorithm
{
public:
  static vtkIMUSkeleton* New();
  vtkTypeMacro(vtkIMUSkeleton, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /// True for the angle a clinician reads first at a main joint (hip, knee and elbow flexion,
  /// ankle dorsiflexion, shoulder elevation or X-Z-Y abduction, either side): `joint` as in
  /// the column "<joint>_JNTANG" and `component` one of its component names. The default
  /// series of a joint-angle chart (imu::body::isMainPrimaryAngle).
  static bool IsMainPrimaryAngle(const char* joint, const char* component);

  /// The segments a sensor is mapped to (Mapping's names: "pelvis", "thorax", "scapula_left",
  /// ..., "foot_right", "head"), in the model's order.
  static int GetNumberOfSegments();
  static std::string GetSegmentName(int segment);

  enum MountingModes
  {
    MOUNTING_THESIS = 0,
    MOUNTING_NPOSE = 1,
    MOUNTING_NPOSE_PER_SENSOR_HEADING = 2,
    MOUNTING_FUNCTIONAL = 3
  };
  enum RootModes
  {
    ROOT_PELVIS_FIXED = 0,
    ROOT_LOWEST_POINT_ON_GROUND = 1
  };
  enum ReferencePoses
  {
    REFERENCE_N_POSE = 0,
    REFERENCE_T_POSE = 1
  };
  enum ShoulderSequences
  {
    SHOULDER_YXY = 0,
    SHOULDER_XZY = 1
  };

  ///@{
  /// Body height in m; lengths left at 0 are Winter's fractions of it. Default 1.75.
  vtkSetMacro(BodyHeight, double);
  vtkGetMacro(BodyHeight, double);
  ///@}

  ///@{
  /// Segment lengths in m (see imu::body::SegmentLengths); 0 = from BodyHeight,
  /// negative = error. Defaults 0.
  vtkSetMacro(AnkleHeight, double);
  vtkGetMacro(AnkleHeight, double);
  vtkSetMacro(PelvisWidth, double);
  vtkGetMacro(PelvisWidth, double);
  vtkSetMacro(TrunkLength, double);
  vtkGetMacro(TrunkLength, double);
  vtkSetMacro(ShoulderLength, double);
  vtkGetMacro(ShoulderLength, double);
  vtkSetMacro(UpperArmLength, double);
  vtkGetMacro(UpperArmLength, double);
  vtkSetMacro(ForearmLength, double);
  vtkGetMacro(ForearmLength, double);
  vtkSetMacro(HandLength, double);
  vtkGetMacro(HandLength, double);
  vtkSetMacro(ThighLength, double);
  vtkGetMacro(ThighLength, double);
  vtkSetMacro(ShankLength, double);
  vtkGetMacro(ShankLength, double);
  vtkSetMacro(FootLength, double);
  vtkGetMacro(FootLength, double);
  vtkSetMacro(HeadLength, double);
  vtkGetMacro(HeadLength, double);
  ///@}

  ///@{
  /// JSON subject file (imu::skeleton::loadSubjectFile); its values replace
  /// the properties above. Default empty (none).
  vtkSetStdStringFromCharMacro(SubjectFile);
  vtkGetCharFromStdStringMacro(SubjectFile);
  ///@}

  ///@{
  /// "segment=point,..." entries applied over the default mapping. Default empty.
  vtkSetStdStringFromCharMacro(Mapping);
  vtkGetCharFromStdStringMacro(Mapping);
  ///@}

  ///@{
  /// File of "segment=point" lines applied before Mapping. Default empty (none).
  vtkSetStdStringFromCharMacro(MappingFile);
  vtkGetCharFromStdStringMacro(MappingFile);
  ///@}

  ///@{
  /// 0 Thesis, 1 N-pose calibration, 2 N-pose calibration with per-sensor
  /// heading (no magnetometer), 3 N-pose + functional (any placement: gravity in
  /// the still pose, flexion axes from the motion; imu/body/Skeleton.h). Default 3.
  vtkSetClampMacro(Mounting, int, 0, 3);
  vtkGetMacro(Mounting, int);
  ///@}

  ///@{
  /// Reference (N-pose) window, start and end in s; an end not after the start
  /// (default 0, 0) detects the first still second of the trial.
  vtkSetVector2Macro(ReferenceWindow, double);
  vtkGetVector2Macro(ReferenceWindow, double);
  ///@}

  ///@{
  /// The still pose in the reference window: 0 N-pose (arms at the sides), 1 T-pose
  /// (arms abducted 90 deg, palms down). Default 0.
  vtkSetClampMacro(ReferencePose, int, 0, 1);
  vtkGetMacro(ReferencePose, int);
  ///@}

  ///@{
  /// Rotation (deg) of a sensor in the reference window above which a
  /// warning is given. Default 3.
  vtkSetClampMacro(ReferenceTolerance, double, 0.0, 180.0);
  vtkGetMacro(ReferenceTolerance, double);
  ///@}

  ///@{
  /// Facing in the reference pose (deg clockwise from North); used when
  /// EstimateHeading is off (N-pose) or always (per-sensor heading). Default 0.
  vtkSetMacro(ReferenceHeading, double);
  vtkGetMacro(ReferenceHeading, double);
  ///@}

  ///@{
  /// N-pose: estimate the facing from the sensors. Default on.
  vtkSetMacro(EstimateHeading, bool);
  vtkGetMacro(EstimateHeading, bool);
  vtkBooleanMacro(EstimateHeading, bool);
  ///@}

  ///@{
  /// 0 pelvis fixed, 1 lowest point on the ground. Default 0.
  vtkSetClampMacro(Root, int, 0, 1);
  vtkGetMacro(Root, int);
  ///@}

  ///@{
  /// Shoulder angle sequence: 0 ISB Y-X-Y, 1 X-Z-Y. Default 0.
  vtkSetClampMacro(ShoulderSequence, int, 0, 1);
  vtkGetMacro(ShoulderSequence, int);
  ///@}

  ///@{
  /// Adds the head segment (and the neck angle). Default off.
  vtkSetMacro(IncludeHead, bool);
  vtkGetMacro(IncludeHead, bool);
  vtkBooleanMacro(IncludeHead, bool);
  ///@}

  ///@{
  /// Functional knee-axis calibration (imu/body/Skeleton.h): per leg the knee
  /// hinge axis is fitted from the thigh and shank gyroscopes (Seel et al.)
  /// and the shank's mounting turned about its long axis so that the axis is
  /// the segment's Z (flexion axis). Needs `<point>_GYRO`. Default off.
  vtkSetMacro(FunctionalKneeAxis, bool);
  vtkGetMacro(FunctionalKneeAxis, bool);
  vtkBooleanMacro(FunctionalKneeAxis, bool);
  ///@}

  ///@{
  /// Time window (s) of the knee-axis fit; an end not after the start
  /// (default 0, 0) means every row outside the ReferenceWindow.
  vtkSetVector2Macro(KneeAxisWindow, double);
  vtkGetVector2Macro(KneeAxisWindow, double);
  ///@}

  ///@{
  /// Less knee flexion range (deg, 5th to 95th percentile) in the window
  /// keeps the shank's mounting with a warning. Default 20.
  vtkSetClampMacro(KneeAxisMinimumRange, double, 0.0, 180.0);
  vtkGetMacro(KneeAxisMinimumRange, double);
  ///@}

  ///@{
  /// Zero-phase low-pass cutoff (Hz) of the gyroscopes before the knee-axis
  /// fit (0: none); removes the soft-tissue wobble at heel strike. Default 3.
  vtkSetClampMacro(KneeAxisLowPass, double, 0.0, 1000.0);
  vtkGetMacro(KneeAxisLowPass, double);
  ///@}

  ///@{
  /// At most this many TIME_STEPS are advertised (0: TIME_RANGE only). Default 3000.
  vtkSetClampMacro(MaximumTimeSteps, int, 0, 1000000);
  vtkGetMacro(MaximumTimeSteps, int);
  ///@}

protected:
  vtkIMUSkeleton();
  ~vtkIMUSkeleton() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int FillOutputPortInformation(int port, vtkInformation* info) override;
  int RequestInformation(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;
  /// Marks port 2 (joint centres) DATA_NOT_GENERATED unless it is asked for or kept.
  vtkTypeBool ProcessRequest(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;
  int RequestUpdateExtent(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;
  int RequestData(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;

  double BodyHeight = 1.75;
  double AnkleHeight = 0.0;
  double PelvisWidth = 0.0;
  double TrunkLength = 0.0;
  double ShoulderLength = 0.0;
  double UpperArmLength = 0.0;
  double ForearmLength = 0.0;
  double HandLength = 0.0;
  double ThighLength = 0.0;
  double ShankLength = 0.0;
  double FootLength = 0.0;
  double HeadLength = 0.0;
  std::string SubjectFile;
  std::string Mapping;
  std::string MappingFile;
  int Mounting = MOUNTING_FUNCTIONAL;
  double ReferenceWindow[2] = { 0.0, 0.0 };
  double ReferenceTolerance = 3.0;
  int ReferencePose = REFERENCE_N_POSE;
  double ReferenceHeading = 0.0;
  bool EstimateHeading = true;
  int Root = ROOT_PELVIS_FIXED;
  int ShoulderSequence = SHOULDER_YXY;
  bool IncludeHead = false;
  int MaximumTimeSteps = 3000;
  bool FunctionalKneeAxis = false;
  double KneeAxisWindow[2] = { 0.0, 0.0 };
  double KneeAxisMinimumRange = 20.0;
  double KneeAxisLowPass = 3.0;

private:
  vtkIMUSkeleton(const vtkIMUSkeleton&) = delete;
  void operator=(const vtkIMUSkeleton&) = delete;

  /// Rebuilds the skeleton when the input or a property changed; "" or an error.
  std::string Build(vtkTable* input);
  /// The skeleton options from the properties and the table's ORNT points (throws as imu::skeleton
  /// does).
  void FillOptions(const imu::SignalTable& table, imu::skeleton::Options& o);
  /// The live (incremental) path of RequestData, see the class documentation.
  int RequestLive(vtkTable* input, vtkPolyData* output, vtkTable* angles);
  /// What the live state depends on: every property.
  std::string PropertyKey();
  struct vtkInternals;
  vtkInternals* Internals = nullptr;

  std::unique_ptr<imu::skeleton::Skeleton> Model;
  vtkTable* JointAngles = nullptr;
  /// The joint centres of the built model, made on the first request of port 2.
  vtkTable* JointCentres = nullptr;
  bool JointCentresMade = false;
  /// The input's ORNT columns the model was built from (the same arrays: the model reads
  /// the lent orientations in place, so they stay alive while it lives) and where every
  /// input column's values were then (a column that moved is a changed input).
  vtkTable* BuiltColumns = nullptr;
  std::vector<const void*> BuiltPointers;
  vtkMTimeType BuiltInputMTime = 0;
  vtkMTimeType BuiltSelfMTime = 0;
  vtkTable* BuiltInput = nullptr;
  std::string BuildError;
};

#endif
