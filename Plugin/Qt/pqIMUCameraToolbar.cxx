// SPDX-License-Identifier: BSD-3-Clause
#include "pqIMUCameraToolbar.h"

#include "pqIMUPython.h"

#include <QAction>

pqIMUCameraToolbar::pqIMUCameraToolbar(QWidget* parent)
  : Superclass("IMU Camera", parent)
{
  this->setObjectName("IMUCameraToolbar");
  struct Preset
  {
    const char* name;  // vtkIMUBodyCamera preset
    const char* label; // button text
    const char* tip;
  };
  const Preset presets[] = {
    { "default", "Body 3/4",
      "The thesis's default view: in front of the subject, to its right, above" },
    { "front", "Front", "From in front of the subject" },
    { "back", "Back", "From behind the subject" },
    { "left", "Left", "From the subject's left" },
    { "right", "Right", "From the subject's right" },
    { "top", "Top", "From above, the subject's front up" },
  };
  for (const auto& p : presets)
  {
    QAction* action = this->addAction(p.label);
    const QString name = p.name;
    action->setObjectName(QString("Camera_") + p.name);
    action->setToolTip(QString("%1 (relative to the body's facing)").arg(p.tip));
    this->connect(action, &QAction::triggered, this,
      [name]()
      { pqIMUPython::run(QString("gui.camera_active(%1)").arg(pqIMUPython::literal(name))); });
  }
}
