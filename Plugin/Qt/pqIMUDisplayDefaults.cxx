// SPDX-License-Identifier: BSD-3-Clause
#include "pqIMUDisplayDefaults.h"

#include "vtkIMUSkeleton.h"

#include "pqAnimationManager.h"
#include "pqAnimationScene.h"
#include "pqApplicationCore.h"
#include "pqPVApplicationCore.h"
#include "pqDataRepresentation.h"
#include "pqRepresentation.h"
#include "pqServerManagerModel.h"
#include "vtkSMChartSeriesSelectionDomain.h"
#include "vtkSMSettings.h"
#include "vtkSMPropertyHelper.h"
#include "vtkPVDataInformation.h"
#include "vtkSMProxy.h"
#include "vtkSMSourceProxy.h"
#include "vtkSMStringVectorProperty.h"
#include "vtkWeakPointer.h"

#include <QTimer>

#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace
{
pqAnimationScene* activeScene()
{
  pqPVApplicationCore* core = pqPVApplicationCore::instance();
  return core ? core->animationManager()->getActiveScene() : nullptr;
}
}

pqIMUDisplayDefaults::pqIMUDisplayDefaults(QObject* parent)
  : Superclass(parent)
{
}

void pqIMUDisplayDefaults::onStartup()
{
  pqServerManagerModel* model = pqApplicationCore::instance()->getServerManagerModel();
  this->connect(model, &pqServerManagerModel::representationAdded, this,
    &pqIMUDisplayDefaults::representationAdded);
  pqIMUDisplayDefaults::preferMotionBIDSReader();
}

bool pqIMUDisplayDefaults::preferMotionBIDSReader()
{
  // ParaView 5.11's default readers (Settings > General, "Default reader details"): triples of
  // file patterns, description, reader; File > Open with "Supported Files" uses the last
  // matching entry instead of asking. Added once, only where no entry names *_motion.tsv, so
  // a user's own choice stays.
  static const char* const setting = ".settings.RepresentedArrayListSettings.ReaderDetails";
  vtkSMSettings* settings = vtkSMSettings::GetInstance();
  const unsigned int n = settings->GetSettingNumberOfElements(setting);
  for (unsigned int i = 0; i + 2 < n; i += 3)
  {
    if (settings->GetSettingAsString(setting, i, "").find("_motion.tsv") != std::string::npos)
    {
      return false;
    }
  }
  settings->SetSetting(setting, n, std::string("*_motion.tsv *_channels.tsv"));
  settings->SetSetting(
    setting, n + 1, std::string("Motion-BIDS motion (*_motion.tsv, *_channels.tsv)"));
  settings->SetSetting(setting, n + 2, std::string("MotionBIDSReader"));
  return true;
}

void pqIMUDisplayDefaults::onShutdown()
{
  pqServerManagerModel* model = pqApplicationCore::instance()->getServerManagerModel();
  this->disconnect(model, nullptr, this, nullptr);
}

pqIMUDisplayDefaults::Series pqIMUDisplayDefaults::showMainJointAngles(vtkSMProxy* proxy)
{
  auto* visibility = proxy
    ? vtkSMStringVectorProperty::SafeDownCast(proxy->GetProperty("SeriesVisibility"))
    : nullptr;
  auto* domain = visibility ? visibility->FindDomain<vtkSMChartSeriesSelectionDomain>() : nullptr;
  bool columns = false; // any column but the time (a live table before its stream has only that)
  for (unsigned int i = 0; domain && i < domain->GetNumberOfStrings(); ++i)
  {
    columns = columns || std::strcmp(domain->GetString(i), "time") != 0;
  }
  vtkSMPropertyHelper input(proxy, "Input");
  auto* source = vtkSMSourceProxy::SafeDownCast(input.GetAsProxy());
  vtkPVDataInformation* info = source ? source->GetDataInformation(input.GetOutputPort()) : nullptr;
  if (!columns || (info && info->GetNumberOfRows() == 0))
  {
    return Series::None;
  }
  static const std::string tag = "_JNTANG_";
  std::vector<std::string> values;
  std::vector<std::string> labels; // "knee_right flexion" for "knee_right_JNTANG_flexion"
  bool anyAngle = false;
  for (unsigned int i = 0; i < domain->GetNumberOfStrings(); ++i)
  {
    const std::string series = domain->GetString(i);
    const auto at = series.find(tag);
    bool show = false;
    if (at != std::string::npos && at > 0)
    {
      anyAngle = true;
      show = vtkIMUSkeleton::IsMainPrimaryAngle(
        series.substr(0, at).c_str(), series.substr(at + tag.size()).c_str());
      labels.push_back(series);
      labels.push_back(series.substr(0, at) + " " + series.substr(at + tag.size()));
    }
    values.push_back(series);
    values.emplace_back(show ? "1" : "0");
  }
  if (!anyAngle)
  {
    return Series::NoJointAngles;
  }
  visibility->SetElements(values);
  if (auto* label = vtkSMStringVectorProperty::SafeDownCast(proxy->GetProperty("SeriesLabel")))
  {
    label->SetElements(labels);
  }
  proxy->UpdateVTKObjects();
  return Series::MainAnglesShown;
}

void pqIMUDisplayDefaults::representationAdded(pqRepresentation* rep)
{
  vtkSMProxy* proxy = rep ? rep->getProxy() : nullptr;
  if (!proxy || !proxy->GetProperty("Input"))
  {
    return;
  }
  if (proxy->GetProperty("SeriesVisibility"))
  {
    // A chart of a table. A live table has no columns until its stream runs: tried again
    // when the representation's data arrives, until it has columns.
    auto* data = qobject_cast<pqDataRepresentation*>(rep);
    if (pqIMUDisplayDefaults::showMainJointAngles(proxy) == Series::None && data)
    {
      auto connection = std::make_shared<QMetaObject::Connection>();
      *connection = this->connect(data, &pqDataRepresentation::dataUpdated, this,
        [data, connection]()
        {
          // The series list follows the input's data only when its domain is updated
          // (Apply does that; a live source's ticks do not).
          if (auto* p = data->getProxy()->GetProperty("SeriesVisibility"))
          {
            if (auto* d = p->FindDomain<vtkSMChartSeriesSelectionDomain>())
            {
              d->Update(nullptr);
            }
          }
          if (pqIMUDisplayDefaults::showMainJointAngles(data->getProxy()) != Series::None)
          {
            QObject::disconnect(*connection);
            data->renderViewEventually();
          }
        });
    }
    return;
  }
  if (!proxy->GetProperty("RenderLinesAsTubes") || !proxy->GetProperty("LineWidth"))
  {
    return; // neither a chart nor a 3D-view representation (a spreadsheet, ...)
  }
  // The representation's input from its proxy (the pq-side input is resolved only later).
  vtkSMPropertyHelper input(proxy, "Input");
  vtkSMProxy* source = input.GetAsProxy();
  if (!source || input.GetOutputPort() != 0 || !source->GetXMLName() ||
    std::strcmp(source->GetXMLName(), "IMUSkeleton") != 0)
  {
    return;
  }
  vtkSMPropertyHelper(proxy, "RenderLinesAsTubes").Set(1);
  vtkSMPropertyHelper(proxy, "LineWidth").Set(TubeWidth);
  proxy->UpdateVTKObjects();
  // The scene takes the data's steps (and "Snap To TimeSteps") only after the Apply that made
  // this representation: tried when its steps or mode change, once per skeleton.
  this->PendingTime.push_back(source);
  pqAnimationScene* scene = activeScene();
  if (scene)
  {
    this->connect(scene, &pqAnimationScene::timeStepsChanged, this,
      &pqIMUDisplayDefaults::retryTime, Qt::UniqueConnection);
    this->connect(scene, &pqAnimationScene::playModeChanged, this, &pqIMUDisplayDefaults::retryTime,
      Qt::UniqueConnection);
  }
  QTimer::singleShot(0, this, &pqIMUDisplayDefaults::retryTime);
}

void pqIMUDisplayDefaults::retryTime()
{
  std::vector<vtkWeakPointer<vtkSMProxy>> still;
  for (const auto& skeleton : this->PendingTime)
  {
    if (skeleton && !pqIMUDisplayDefaults::makeTimeUsable(skeleton) &&
      !pqIMUDisplayDefaults::timeSettled(skeleton))
    {
      still.push_back(skeleton);
    }
  }
  this->PendingTime.swap(still);
}

bool pqIMUDisplayDefaults::timeSettled(vtkSMProxy* skeleton)
{
  // Nothing more to do for this skeleton: too few steps for the list to matter, or the
  // scene already in another mode with the skeleton's steps known to it.
  pqAnimationScene* scene = activeScene();
  vtkSMProxy* sceneProxy = scene ? scene->getProxy() : nullptr;
  vtkSMPropertyHelper steps(skeleton, "TimestepValues", /*quiet=*/true);
  return !sceneProxy || steps.GetNumberOfElements() < ManyTimeSteps ||
    (vtkSMPropertyHelper(sceneProxy, "PlayMode").GetAsInt() != 2 &&
      scene->getTimeSteps().size() >= static_cast<int>(steps.GetNumberOfElements()));
}

bool pqIMUDisplayDefaults::makeTimeUsable(vtkSMProxy* skeleton)
{
  pqAnimationScene* scene = activeScene();
  vtkSMProxy* sceneProxy = scene ? scene->getProxy() : nullptr;
  if (!sceneProxy || vtkSMPropertyHelper(sceneProxy, "PlayMode").GetAsInt() != 2)
  {
    return false; // not "Snap To TimeSteps": the user's (or a state's) choice stands
  }
  skeleton->UpdatePropertyInformation();
  vtkSMPropertyHelper steps(skeleton, "TimestepValues", /*quiet=*/true);
  const unsigned int n = steps.GetNumberOfElements();
  if (n < ManyTimeSteps)
  {
    return false;
  }
  // A list of thousands of steps is no time control: Sequence mode takes a time in seconds in
  // the toolbar and plays PlaybackFramesPerSecond frames per second of the recording.
  const double t0 = steps.GetAsDouble(0);
  const double t1 = steps.GetAsDouble(n - 1);
  vtkSMPropertyHelper(sceneProxy, "PlayMode").Set(0);
  vtkSMPropertyHelper(sceneProxy, "NumberOfFrames")
    .Set(static_cast<int>(std::lround((t1 - t0) * PlaybackFramesPerSecond)) + 1);
  sceneProxy->UpdateVTKObjects();
  return true;
}
