// SPDX-License-Identifier: BSD-3-Clause
#include "pqIMUFigureDefaults.h"

#include "pqApplicationCore.h"
#include "pqRepresentation.h"
#include "pqServerManagerModel.h"
#include "vtkSMPropertyHelper.h"
#include "vtkSMProxy.h"

#include <cstring>

pqIMUFigureDefaults::pqIMUFigureDefaults(QObject* parent)
  : Superclass(parent)
{
}

void pqIMUFigureDefaults::onStartup()
{
  pqServerManagerModel* model = pqApplicationCore::instance()->getServerManagerModel();
  this->connect(model, &pqServerManagerModel::representationAdded, this,
    &pqIMUFigureDefaults::representationAdded);
}

void pqIMUFigureDefaults::onShutdown()
{
  pqServerManagerModel* model = pqApplicationCore::instance()->getServerManagerModel();
  this->disconnect(model, nullptr, this, nullptr);
}

void pqIMUFigureDefaults::representationAdded(pqRepresentation* rep)
{
  vtkSMProxy* proxy = rep ? rep->getProxy() : nullptr;
  if (!proxy || !proxy->GetProperty("RenderLinesAsTubes") || !proxy->GetProperty("LineWidth") ||
    !proxy->GetProperty("Input"))
  {
    return; // not a 3D-view representation (a spreadsheet, a chart, ...)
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
}
