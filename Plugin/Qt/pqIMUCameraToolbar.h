// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   pqIMUCameraToolbar
 * @brief   The thesis's camera buttons as a toolbar: default three-quarter view, front, back,
 *          left, right, top, relative to the subject's own facing (not the world axes).
 *
 * Each button points the active 3D view at the IMUSkeleton figure it shows, at the current
 * time (imumocap.gui.camera_active -> vtkIMUBodyCamera), so "front" is in front of the
 * subject whichever way it walks.
 */
#ifndef pqIMUCameraToolbar_h
#define pqIMUCameraToolbar_h

#include <QToolBar>

class pqIMUCameraToolbar : public QToolBar
{
  Q_OBJECT
  typedef QToolBar Superclass;

public:
  pqIMUCameraToolbar(QWidget* parent = nullptr);
  ~pqIMUCameraToolbar() override = default;

private:
  Q_DISABLE_COPY(pqIMUCameraToolbar)
};

#endif
