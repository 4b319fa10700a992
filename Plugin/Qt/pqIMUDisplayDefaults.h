// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   pqIMUDisplayDefaults
 * @brief   The first look of the plugin's outputs: the figure as lit tubes, a joint-angle chart
 *          with the main joints' primary angles.
 *
 * ParaView draws a polydata's lines one pixel wide, so IMUSkeleton's stick figure reads as a
 * scribble; and a new line chart of a joint-angle table plots every column's magnitude (the
 * meaningless norm of an angle triple) and the time. When a representation is made, this
 * auto-start component (paraview_plugin_add_auto_start) sets
 * - for an IMUSkeleton figure (port 0) in a 3D view: RenderLinesAsTubes, LineWidth 8 px, and
 *   a usable time toolbar (makeTimeUsable);
 * - for a chart of any table with `<joint>_JNTANG` columns (IMUSkeleton, IMUVirtualSubject,
 *   IMUMarkerAngles, a Motion-BIDS derivative): only the main joints' primary angles shown
 *   (vtkIMUSkeleton::IsMainPrimaryAngle: hip, knee and elbow flexion, ankle dorsiflexion, shoulder
 *   elevation, both sides) against `time`; a live chart as soon as its stream has columns.
 * Every other representation, and any later change by the user, is left alone. On startup it
 * also makes the Motion-BIDS reader the default for *_motion.tsv (ParaView 5.11 cannot rank
 * readers, so File > Open would ask between it and the CSV reader). Works for
 * representations made in the Pipeline Browser, from the Python shell or from a state file
 * (a state's saved series selection is applied after this and wins).
 */
#ifndef pqIMUDisplayDefaults_h
#define pqIMUDisplayDefaults_h

#include <QObject>

#include "vtkSMProxy.h"
#include "vtkWeakPointer.h"

#include <vector>

class pqRepresentation;
class vtkSMProxy;

class pqIMUDisplayDefaults : public QObject
{
  Q_OBJECT
  typedef QObject Superclass;

public:
  pqIMUDisplayDefaults(QObject* parent = nullptr);
  ~pqIMUDisplayDefaults() override = default;

  void onStartup();
  void onShutdown();

  /// Line width (px) of the figure's tubes.
  static constexpr double TubeWidth = 8.0;

  /// What showMainJointAngles found.
  enum class Series
  {
    None,           ///< no rows or no series but time yet (a live table before its stream)
    NoJointAngles,  ///< series, none a joint angle: nothing changed
    MainAnglesShown ///< only the main joints' primary angles are visible now
  };
  /// Sets a chart representation's series visibility to the main joints' primary angles.
  static Series showMainJointAngles(vtkSMProxy* chartRepresentation);

  /// ParaView's time toolbar in "Snap To TimeSteps" mode lists every step: for a skeleton of
  /// at least ManyTimeSteps steps (a recording of minutes at 100 Hz) the scene is set to
  /// Sequence mode over the same time range, PlaybackFramesPerSecond frames per second of the
  /// recording, so the toolbar takes a time in seconds. Done once, after the Apply that first
  /// shows a skeleton's figure; a scene in another mode is left alone. True when it changed.
  static bool makeTimeUsable(vtkSMProxy* skeleton);
  static constexpr unsigned int ManyTimeSteps = 500;
  static constexpr double PlaybackFramesPerSecond = 25.0;

  /// Makes the Motion-BIDS reader File > Open's default for *_motion.tsv and *_channels.tsv
  /// (ParaView's "Default reader details" setting) unless an entry for them exists; true when
  /// it added one.
  static bool preferMotionBIDSReader();

private Q_SLOTS:
  void representationAdded(pqRepresentation* rep);
  /// makeTimeUsable for the skeletons shown since, until each is done.
  void retryTime();

private:
  Q_DISABLE_COPY(pqIMUDisplayDefaults)
  static bool timeSettled(vtkSMProxy* skeleton);
  std::vector<vtkWeakPointer<vtkSMProxy>> PendingTime;
};

#endif
