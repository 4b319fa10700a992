// SPDX-License-Identifier: BSD-3-Clause
#include "pqIMUSessionPanel.h"

#include "pqIMUPython.h"

#include "pqActiveObjects.h"
#include "pqApplicationCore.h"
#include "pqServerManagerModel.h"
#include "pqCoreUtilities.h"
#include "pqDataRepresentation.h"
#include "pqPipelineSource.h"
#include "pqPropertiesPanel.h"
#include "pqProxy.h"
#include "vtkPVArrayInformation.h"
#include "vtkPVDataInformation.h"
#include "vtkPVDataSetAttributesInformation.h"
#include "vtkSMPropertyHelper.h"
#include "vtkSMSourceProxy.h"

#include <QCheckBox>
#include <QComboBox>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QMap>
#include <QPushButton>
#include <QSet>
#include <QSignalBlocker>
#include <QVBoxLayout>

#include <cstring>

namespace
{
const char* const kTypes[] = { "ACCEL", "GYRO", "MAGN", "ORNT", "POS" };
const char* const kOwnRecording = "(the session's own recording)";

QPushButton* button(const QString& text, const char* name, const QString& tip, QWidget* parent)
{
  auto* b = new QPushButton(text, parent);
  b->setObjectName(name);
  b->setToolTip(tip);
  return b;
}
}

pqIMUSessionPanel::pqIMUSessionPanel(QWidget* parent)
  : Superclass(parent)
{
  this->setWindowTitle("IMU Session");
  pqIMUPython::prepare();
  auto* body = new QWidget(this);
  body->setObjectName("SessionBody");
  auto* layout = new QVBoxLayout(body);

  this->Source = new QLabel(body);
  this->Source->setObjectName("Source");
  this->Source->setWordWrap(true);
  layout->addWidget(this->Source);

  this->Build = button("Build standard pipeline", "BuildPipeline",
    "Calibration, filtering, orientation fusion and the skeleton for the selected source, with "
    "the settings recommended for what it contains; the figure beside a chart of the main "
    "joint angles in a new layout \"IMU Session\".",
    body);
  layout->addWidget(this->Build);

  this->SensorAxes = new QCheckBox("Sensor axes on the figure", body);
  this->SensorAxes->setObjectName("SensorAxes");
  this->SensorAxes->setToolTip("Each sensor's axes (x red, y green, z blue) at the centre of its "
                               "segment, as the calibration placed it.");
  layout->addWidget(this->SensorAxes);
  this->connect(this->SensorAxes, &QCheckBox::toggled, this, &pqIMUSessionPanel::sensorAxesToggled);

  auto* live = new QGroupBox("Live session", body);
  live->setObjectName("LiveSession");
  auto* liveLayout = new QVBoxLayout(live);
  this->MagnetometerCalibration = new QCheckBox("Magnetometer calibration", live);
  this->MagnetometerCalibration->setObjectName("MagCalib");
  this->MagnetometerCalibration->setChecked(false);
  this->MagnetometerCalibration->setToolTip(
    "Fit each magnetometer's ellipsoid (hard and soft iron) and use the magnetometers in the "
    "fusion (9D): tick it after turning the sensors through all directions at the start of the "
    "session. Off: 6D fusion, heading from the gyroscopes.");
  this->GyroscopeCalibration = new QCheckBox("Gyroscope calibration", live);
  this->GyroscopeCalibration->setObjectName("GyroCalib");
  this->GyroscopeCalibration->setChecked(true);
  this->GyroscopeCalibration->setToolTip(
    "Remove each gyroscope's bias, measured while the sensors lie still (at least 1 s).");
  this->RecordOnly = new QCheckBox("Record only (no model)", live);
  this->RecordOnly->setObjectName("RecordOnly");
  this->RecordOnly->setToolTip("The thesis's \"Data Collect Only\": the station records to its "
                               "Recording Directory, no skeleton is computed.");
  liveLayout->addWidget(this->MagnetometerCalibration);
  liveLayout->addWidget(this->GyroscopeCalibration);
  liveLayout->addWidget(this->RecordOnly);
  layout->addWidget(live);

  auto* trial = new QHBoxLayout();
  trial->addWidget(new QLabel("Calibration trial", body));
  this->CalibrationTrial = new QComboBox(body);
  this->CalibrationTrial->setObjectName("CalibrationTrial");
  this->CalibrationTrial->setToolTip(
    "The recording the calibration is computed from: a separate trial of the same sensors "
    "(turned through all directions, lying still), or the session's own recording.");
  trial->addWidget(this->CalibrationTrial, 1);
  layout->addLayout(trial);
  // A choice (by the user or a recorded test) changes the index; refresh() repopulates the
  // list with its signals blocked.
  this->connect(this->CalibrationTrial, QOverload<int>::of(&QComboBox::currentIndexChanged), this,
    &pqIMUSessionPanel::calibrationTrialChosen);

  auto* sensor = new QGroupBox("Selected sensor", body);
  sensor->setObjectName("SelectedSensor");
  auto* sensorLayout = new QVBoxLayout(sensor);
  this->Sensor = new QComboBox(sensor);
  this->Sensor->setObjectName("Sensor");
  sensorLayout->addWidget(this->Sensor);
  auto* tabs = new QHBoxLayout();
  this->Raw = button("Raw", "RawViews",
    "The sensor's gyroscope, accelerometer and magnetometer as recorded: signal with its norm, "
    "unit vector.",
    sensor);
  this->Filtered =
    button("Filtered", "FilteredViews", "The same after the session's Butterworth filter.", sensor);
  this->Calibration = button("Calibration", "CalibrationViews",
    "The calibrated signals and what the calibration found for this sensor (raw min/max, "
    "offsets, fit residual, coverage).",
    sensor);
  tabs->addWidget(this->Raw);
  tabs->addWidget(this->Filtered);
  tabs->addWidget(this->Calibration);
  sensorLayout->addLayout(tabs);
  layout->addWidget(sensor);

  this->Status = new QLabel(body);
  this->Status->setObjectName("Status");
  this->Status->setWordWrap(true);
  layout->addWidget(this->Status);
  layout->addStretch(1);
  this->setWidget(body);

  this->connect(this->Build, &QPushButton::clicked, this, &pqIMUSessionPanel::build);
  this->connect(this->Raw, &QPushButton::clicked, this, [this]() { this->showSensor("raw"); });
  this->connect(
    this->Filtered, &QPushButton::clicked, this, [this]() { this->showSensor("filtered"); });
  this->connect(
    this->Calibration, &QPushButton::clicked, this, [this]() { this->showSensor("calibration"); });
  this->connect(this->MagnetometerCalibration, &QCheckBox::toggled, this,
    &pqIMUSessionPanel::calibrationToggled);
  this->connect(
    this->GyroscopeCalibration, &QCheckBox::toggled, this, &pqIMUSessionPanel::calibrationToggled);
  pqServerManagerModel* model = pqApplicationCore::instance()->getServerManagerModel();
  this->connect(model, &pqServerManagerModel::sourceAdded, this, &pqIMUSessionPanel::refresh);
  this->connect(model, &pqServerManagerModel::sourceRemoved, this, &pqIMUSessionPanel::refresh);
  pqActiveObjects& active = pqActiveObjects::instance();
  this->connect(&active, &pqActiveObjects::sourceChanged, this, &pqIMUSessionPanel::refresh);
  this->connect(&active, &pqActiveObjects::dataUpdated, this, &pqIMUSessionPanel::refresh);
  this->refresh();
}

vtkSMSourceProxy* pqIMUSessionPanel::rootSource(pqPipelineSource* active)
{
  vtkSMProxy* proxy = active ? active->getProxy() : nullptr;
  for (int depth = 0; proxy && depth < 64; ++depth)
  {
    if (!proxy->GetProperty("Input"))
    {
      break;
    }
    vtkSMProxy* upstream = vtkSMPropertyHelper(proxy, "Input").GetAsProxy();
    if (!upstream)
    {
      break;
    }
    proxy = upstream;
  }
  return vtkSMSourceProxy::SafeDownCast(proxy);
}

void pqIMUSessionPanel::refresh()
{
  pqPipelineSource* active = pqActiveObjects::instance().activeSource();
  vtkSMSourceProxy* root = pqIMUSessionPanel::rootSource(active);
  const QString previous = this->Sensor->currentText();
  this->Sensor->clear();
  this->Live = root && root->GetXMLName() && std::strcmp(root->GetXMLName(), "IMUBaseStation") == 0;
  QStringList sensors;
  QMap<QString, QStringList> kinds;
  int rows = 0;
  if (root && root->GetNumberOfOutputPorts() > 0)
  {
    vtkPVDataInformation* info = root->GetDataInformation(0);
    vtkPVDataSetAttributesInformation* columns = info ? info->GetRowDataInformation() : nullptr;
    rows = info ? static_cast<int>(info->GetNumberOfRows()) : 0;
    for (int i = 0; columns && i < columns->GetNumberOfArrays(); ++i)
    {
      const QString name = columns->GetArrayInformation(i)->GetName();
      const int cut = name.lastIndexOf('_');
      const QString kind = name.mid(cut + 1);
      bool known = false;
      for (const char* t : kTypes)
      {
        known = known || kind == t;
      }
      if (cut <= 0 || !known)
      {
        continue;
      }
      const QString point = name.left(cut);
      if (!kinds.contains(point))
      {
        sensors << point;
      }
      kinds[point] << kind;
    }
  }
  this->Sensor->addItems(sensors);
  if (sensors.contains(previous))
  {
    this->Sensor->setCurrentText(previous);
  }
  QSet<QString> signalTypes;
  for (const auto& k : kinds)
  {
    for (const auto& t : k)
    {
      signalTypes.insert(t);
    }
  }
  QStringList typeList = signalTypes.values();
  typeList.sort();
  const bool applied = active && active->modifiedState() != pqProxy::UNINITIALIZED;
  if (!root)
  {
    this->Source->setText("Open a recording (File > Open) or add a live source "
                          "(Sources > IMU Motion Capture > IMU Base Station), then select it.");
  }
  else if (sensors.isEmpty())
  {
    this->Source->setText(QString("<b>%1</b>: %2")
                            .arg(root->GetXMLLabel())
                            .arg(applied ? "no sensor columns (<point>_ACCEL, _GYRO, ...)"
                                         : "not applied yet; Build applies it"));
  }
  else
  {
    this->Source->setText(QString("<b>%1</b>: %2, %3 sensors (%4), %5 rows")
                            .arg(root->GetXMLLabel())
                            .arg(this->Live ? "live" : "recording")
                            .arg(sensors.size())
                            .arg(typeList.join(", "))
                            .arg(rows));
  }
  const QList<pqPipelineSource*> sources =
    pqApplicationCore::instance()->getServerManagerModel()->findItems<pqPipelineSource*>();
  this->showSessionState(root, sources);
  this->Build->setEnabled(root != nullptr);
  this->MagnetometerCalibration->setEnabled(this->Live);
  this->GyroscopeCalibration->setEnabled(this->Live);
  this->RecordOnly->setEnabled(this->Live);
  const bool any = !sensors.isEmpty();
  this->Raw->setEnabled(any);
  this->Filtered->setEnabled(any);
  this->Calibration->setEnabled(any);
}

void pqIMUSessionPanel::showSessionState(
  vtkSMSourceProxy* root, const QList<pqPipelineSource*>& sources)
{
  // The calibration trials: every source without an input but this one, each known by its
  // proxy (two readers may carry the same file name); the one shown is the trial the
  // session's calibration stage uses now.
  vtkSMProxy* inUse = nullptr;
  vtkSMProxy* calibration = nullptr;
  for (pqPipelineSource* source : sources)
  {
    vtkSMProxy* proxy = source->getProxy();
    if (root && proxy->GetXMLName() && std::strcmp(proxy->GetXMLName(), "IMUCalibration") == 0 &&
      vtkSMPropertyHelper(proxy, "Input").GetAsProxy() == root)
    {
      calibration = proxy;
      inUse = vtkSMPropertyHelper(proxy, "Calibration").GetAsProxy();
    }
  }
  if (this->Live && calibration)
  {
    // A built live session: the boxes say what its calibration stage does now (before a build
    // they are the choice for the next one, as the thesis's boxes were for the next start).
    const QSignalBlocker quietMag(this->MagnetometerCalibration);
    const QSignalBlocker quietGyro(this->GyroscopeCalibration);
    this->MagnetometerCalibration->setChecked(
      vtkSMPropertyHelper(calibration, "MagnetometerMethod").GetAsInt() != 0);
    this->GyroscopeCalibration->setChecked(
      vtkSMPropertyHelper(calibration, "GyroscopeBias").GetAsInt() != 0);
  }
  {
    const QSignalBlocker quiet(this->CalibrationTrial);
    this->CalibrationTrial->clear();
    this->CalibrationTrial->addItem(kOwnRecording, QString());
    for (pqPipelineSource* source : sources)
    {
      vtkSMProxy* proxy = source->getProxy();
      if (proxy != root && !proxy->GetProperty("Input"))
      {
        this->CalibrationTrial->addItem(source->getSMName(), QString(proxy->GetGlobalIDAsString()));
        if (proxy == inUse)
        {
          this->CalibrationTrial->setCurrentIndex(this->CalibrationTrial->count() - 1);
        }
      }
    }
  }
  // "Sensor axes" says whether this session's axes are on screen (a reloaded state, or a
  // session built from a script, included).
  bool axesShown = false;
  for (pqPipelineSource* source : sources)
  {
    if (root && source->getSMName() == "Sensor x axes" &&
      pqIMUSessionPanel::rootSource(source) == root)
    {
      for (pqDataRepresentation* representation : source->getRepresentations(nullptr))
      {
        axesShown = axesShown || representation->isVisible();
      }
    }
  }
  {
    const QSignalBlocker quiet(this->SensorAxes);
    this->SensorAxes->setChecked(axesShown);
  }
}

void pqIMUSessionPanel::applyIfNeeded()
{
  pqPipelineSource* active = pqActiveObjects::instance().activeSource();
  if (active && active->modifiedState() != pqProxy::UNMODIFIED)
  {
    for (pqPropertiesPanel* panel :
      pqCoreUtilities::mainWidget()->findChildren<pqPropertiesPanel*>())
    {
      panel->apply();
      break;
    }
  }
}

void pqIMUSessionPanel::report(bool ok, const QString& what)
{
  this->Status->setText(
    ok ? what + ": done." : what + ": failed; the reason is in Output Messages.");
  this->refresh();
}

void pqIMUSessionPanel::build()
{
  this->applyIfNeeded();
  const QString call = QString("gui.build_active(magnetometer=%1, gyroscope=%2, record_only=%3)")
                         .arg(this->MagnetometerCalibration->isChecked() ? "True" : "False")
                         .arg(this->GyroscopeCalibration->isChecked() ? "True" : "False")
                         .arg(this->Live && this->RecordOnly->isChecked() ? "True" : "False");
  this->report(pqIMUPython::run(call), "Build standard pipeline");
}

void pqIMUSessionPanel::showSensor(const QString& stage)
{
  this->applyIfNeeded();
  const QString sensor = this->Sensor->currentText();
  const QString call = QString("gui.sensor_view_active(%1, %2)")
                         .arg(pqIMUPython::literal(sensor), pqIMUPython::literal(stage));
  this->report(pqIMUPython::run(call), QString("%1 views of %2").arg(stage, sensor));
}

void pqIMUSessionPanel::calibrationToggled()
{
  if (!this->Live)
  {
    return;
  }
  const QString call = QString("gui.set_calibration_active(%1, %2)")
                         .arg(this->MagnetometerCalibration->isChecked() ? "True" : "False")
                         .arg(this->GyroscopeCalibration->isChecked() ? "True" : "False");
  this->report(pqIMUPython::run(call), "Live calibration");
}

void pqIMUSessionPanel::calibrationTrialChosen()
{
  const QString id = this->CalibrationTrial->currentData().toString();
  const QString name = id.isEmpty() ? QString() : this->CalibrationTrial->currentText();
  const QString call = QString("gui.set_calibration_trial_active(%1, proxy_id=%2)")
                         .arg(pqIMUPython::literal(name), pqIMUPython::literal(id));
  this->report(pqIMUPython::run(call), "Calibration trial");
}

void pqIMUSessionPanel::sensorAxesToggled(bool visible)
{
  const QString call = QString("gui.sensor_axes_active(%1)").arg(visible ? "True" : "False");
  this->report(pqIMUPython::run(call), visible ? "Sensor axes shown" : "Sensor axes hidden");
}
