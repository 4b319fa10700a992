// SPDX-License-Identifier: BSD-3-Clause
#include "vtkSMIMUBaseStationProxy.h"

#include "vtkObjectFactory.h"
#include "vtkSMPropertyHelper.h"

vtkStandardNewMacro(vtkSMIMUBaseStationProxy);

int vtkSMIMUBaseStationProxy::LoadXMLState(vtkPVXMLElement* element, vtkSMProxyLocator* locator)
{
  const int loaded = this->Superclass::LoadXMLState(element, locator);
  if (loaded && this->GetProperty("Streaming"))
  {
    vtkSMPropertyHelper(this, "Streaming").Set(0);
  }
  return loaded;
}

void vtkSMIMUBaseStationProxy::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
}
