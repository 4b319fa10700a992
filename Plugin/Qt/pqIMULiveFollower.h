// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   pqIMULiveFollower
 * @brief   GUI part of the plugin: every view downstream of a live source
 *          redraws when the source has new samples.
 *
 * ParaView 5.11's live-source support (pqLiveSourceBehavior) polls each
 * proxy with a `<LiveSource>` hint on a timer; when `GetNeedsUpdate()` says
 * yes it marks the proxy modified and renders the views that show *that
 * proxy's* outputs. A live table is rarely shown itself: the skeleton of
 * IMUSkeleton sits in a 3D view and its joint angles in a chart, two or three
 * filters further down, so nothing the user looks at was redrawn.
 *
 * This auto-start component closes the gap with ParaView's own signals, not a
 * second timer: it observes the `ModifiedEvent` that the live behaviour's
 * MarkModified() raises on the proxies whose hints also carry
 * `<LiveSourceRendersConsumers/>` (the plugin's IMUBaseStation), and then asks
 * every view that shows any output of any stage downstream (transitively,
 * whatever filter it is: ParaView's own Tube or Calculator too) for a render.
 * pqView::render() is deferred and collapsed, so a view shown by several
 * stages draws once per tick, after the live behaviour's own renders, at the
 * live source's interval, paused while the user drags a view like the rest of
 * ParaView's live mode. Apply also raises the event, and a render then is what
 * Apply does anyway.
 */
#ifndef pqIMULiveFollower_h
#define pqIMULiveFollower_h

#include <QList>
#include <QObject>
#include <QPointer>

#include "vtkNew.h"

class pqPipelineSource;
class vtkEventQtSlotConnect;
class vtkObject;

class pqIMULiveFollower : public QObject
{
  Q_OBJECT
  typedef QObject Superclass;

public:
  pqIMULiveFollower(QObject* parent = nullptr);
  ~pqIMULiveFollower() override;

  void onStartup();
  void onShutdown();

  /// The views that show an output of a stage downstream of `source`
  /// (its consumers, their consumers, ...), each once; not `source`'s own.
  static QList<class pqView*> downstreamViews(pqPipelineSource* source);

private Q_SLOTS:
  void sourceAdded(pqPipelineSource* source);
  void sourceRemoved(pqPipelineSource* source);
  void liveSourceModified(vtkObject* caller, unsigned long, void* clientData, void* callData);

private:
  Q_DISABLE_COPY(pqIMULiveFollower)
  vtkNew<vtkEventQtSlotConnect> Connector;
  QList<QPointer<pqPipelineSource>> Followed;
};

#endif
