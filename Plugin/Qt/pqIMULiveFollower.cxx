// SPDX-License-Identifier: BSD-3-Clause
#include "pqIMULiveFollower.h"

#include "pqApplicationCore.h"
#include "pqPipelineSource.h"
#include "pqServerManagerModel.h"
#include "pqView.h"
#include "vtkCommand.h"
#include "vtkEventQtSlotConnect.h"
#include "vtkPVXMLElement.h"
#include "vtkSMProxy.h"

#include <QSet>

namespace
{
/// The hint (next to <LiveSource>) that asks for downstream views to follow.
constexpr const char* FollowHint = "LiveSourceRendersConsumers";

bool wantsFollowers(pqPipelineSource* source)
{
  vtkSMProxy* proxy = source ? source->getProxy() : nullptr;
  vtkPVXMLElement* hints = proxy ? proxy->GetHints() : nullptr;
  return hints && hints->FindNestedElementByName("LiveSource") &&
    hints->FindNestedElementByName(FollowHint);
}
} // namespace

pqIMULiveFollower::pqIMULiveFollower(QObject* parent)
  : Superclass(parent)
{
}

pqIMULiveFollower::~pqIMULiveFollower() = default;

void pqIMULiveFollower::onStartup()
{
  pqServerManagerModel* model = pqApplicationCore::instance()->getServerManagerModel();
  this->connect(model, &pqServerManagerModel::sourceAdded, this, &pqIMULiveFollower::sourceAdded);
  this->connect(
    model, &pqServerManagerModel::preSourceRemoved, this, &pqIMULiveFollower::sourceRemoved);
  // Sources that exist already (the plugin loaded after a state, say).
  for (pqPipelineSource* source : model->findItems<pqPipelineSource*>())
  {
    this->sourceAdded(source);
  }
}

void pqIMULiveFollower::onShutdown()
{
  this->Connector->Disconnect();
  this->Followed.clear();
}

void pqIMULiveFollower::sourceAdded(pqPipelineSource* source)
{
  if (!wantsFollowers(source) || this->Followed.contains(source))
  {
    return;
  }
  this->Followed.push_back(source);
  this->Connector->Connect(source->getProxy(), vtkCommand::ModifiedEvent, this,
    SLOT(liveSourceModified(vtkObject*, unsigned long, void*, void*)));
}

void pqIMULiveFollower::sourceRemoved(pqPipelineSource* source)
{
  if (this->Followed.removeAll(source) > 0)
  {
    this->Connector->Disconnect(source->getProxy());
  }
}

void pqIMULiveFollower::liveSourceModified(vtkObject* caller, unsigned long, void*, void* callData)
{
  // MarkModified(proxy) passes the proxy that changed: the source itself from
  // the live timer and from Apply. Anything else (a producer's change
  // travelling through) is left to ParaView.
  if (callData != caller)
  {
    return;
  }
  pqServerManagerModel* model = pqApplicationCore::instance()->getServerManagerModel();
  pqPipelineSource* source = model->findItem<pqPipelineSource*>(vtkSMProxy::SafeDownCast(caller));
  for (pqView* view : pqIMULiveFollower::downstreamViews(source))
  {
    view->render();
  }
}

QList<pqView*> pqIMULiveFollower::downstreamViews(pqPipelineSource* source)
{
  QList<pqView*> views;
  if (!source)
  {
    return views;
  }
  QSet<pqPipelineSource*> seen{ source };
  QList<pqPipelineSource*> todo = source->getAllConsumers();
  while (!todo.isEmpty())
  {
    pqPipelineSource* stage = todo.takeFirst();
    if (!stage || seen.contains(stage))
    {
      continue;
    }
    seen.insert(stage);
    for (pqView* view : stage->getViews())
    {
      if (!views.contains(view))
      {
        views.push_back(view);
      }
    }
    todo.append(stage->getAllConsumers());
  }
  return views;
}
