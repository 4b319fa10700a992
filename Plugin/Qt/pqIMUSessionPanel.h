// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   pqIMUSessionPanel
 * @brief   The "IMU Session" dock panel: the thesis's application controls inside ParaView.
 *
 * For the active recording or live source (or any stage after it) the panel says what the
 * source delivers (sensors, signals, live or recorded) and offers:
 * - "Build standard pipeline": calibration -> filtering -> fusion -> skeleton with the settings
 *   recommended for what the input contains, shown as the figure (tubes, joint spheres, the
 *   default three-quarter view) beside a chart of the main joints' primary angles
 *   (imumocap.session.build); an unapplied reader is applied first, as Apply would;
 * - for a live source, the thesis's "Mag Calib" / "Gyr Calib" check boxes (the calibration
 *   stage's magnetometer fit and gyroscope bias) and "Record only" (no model: the station
 *   records to its Recording Directory while a chart shows the stream);
 * - "Calibration trial": the recording the calibration stage computes from (IMUCalibration's
 *   second input, which ParaView's Filters menu cannot set at creation), or the session's own;
 * - "Sensor axes": each sensor's axes (x red, y green, z blue) drawn on its segment;
 * - for the selected sensor, the thesis's raw / filtered / calibration tabs as layouts of
 *   charts (signal with its norm, unit vector; the calibration's min/max, offsets, residual,
 *   coverage).
 * Every action is one call into imumocap.gui (pqIMUPython), the code a pvpython script uses.
 */
#ifndef pqIMUSessionPanel_h
#define pqIMUSessionPanel_h

#include <QDockWidget>
#include <QList>

class QCheckBox;
class QComboBox;
class QLabel;
class QPushButton;
class pqPipelineSource;
class vtkSMSourceProxy;

class pqIMUSessionPanel : public QDockWidget
{
  Q_OBJECT
  typedef QDockWidget Superclass;

public:
  pqIMUSessionPanel(QWidget* parent = nullptr);
  ~pqIMUSessionPanel() override = default;

  /// The recording or live source the active source comes from (nullptr when none).
  static vtkSMSourceProxy* rootSource(pqPipelineSource* active);

private Q_SLOTS:
  void refresh();
  void build();
  void showSensor(const QString& stage);
  void calibrationToggled();
  void calibrationTrialChosen();
  void sensorAxesToggled(bool visible);

private:
  Q_DISABLE_COPY(pqIMUSessionPanel)
  /// Applies the active source when it was never applied (the Properties panel's Apply).
  void applyIfNeeded();
  void report(bool ok, const QString& what);
  /// The controls that show the state of the session below `root` (built here, by a script or
  /// loaded from a state): the calibration trial in use, the live calibration boxes once a
  /// calibration stage exists, and whether the sensor axes are on screen.
  void showSessionState(vtkSMSourceProxy* root, const QList<pqPipelineSource*>& sources);

  QLabel* Source;
  QPushButton* Build;
  QCheckBox* MagnetometerCalibration;
  QCheckBox* GyroscopeCalibration;
  QCheckBox* RecordOnly;
  QComboBox* CalibrationTrial;
  QCheckBox* SensorAxes;
  QComboBox* Sensor;
  QPushButton* Raw;
  QPushButton* Filtered;
  QPushButton* Calibration;
  QLabel* Status;
  bool Live = false;
};

#endif
