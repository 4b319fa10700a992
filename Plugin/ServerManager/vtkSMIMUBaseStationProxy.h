// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkSMIMUBaseStationProxy
 * @brief   Server-manager proxy of IMUBaseStation: a loaded state does not
 *          open devices by itself.
 *
 * A state file is a picture of a pipeline, not an order to start streaming
 * (a USB station would claim every MTi on the bus, a Trigno one connect to
 * the lab's server, and a recording would start a new run). After the
 * properties are loaded from a state file this proxy turns `Streaming` off,
 * so the station comes back stopped with every other setting as saved and
 * streams only when the user ticks *Streaming* and presses *Apply* (or sets
 * `Streaming = 1` in a script). Until then the source delivers the idle live
 * table that the stages after it pass on quietly.
 *
 * Used through the XML element `<IMUBaseStationProxy>` (ParaView makes the
 * proxy class from the element name, "vtkSM" + name).
 */
#ifndef vtkSMIMUBaseStationProxy_h
#define vtkSMIMUBaseStationProxy_h

#include "IMUServerManagerModule.h" // for export macro
#include "vtkSMSourceProxy.h"

class IMUSERVERMANAGER_EXPORT vtkSMIMUBaseStationProxy : public vtkSMSourceProxy
{
public:
  static vtkSMIMUBaseStationProxy* New();
  vtkTypeMacro(vtkSMIMUBaseStationProxy, vtkSMSourceProxy);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /// Loads the state, then sets Streaming to 0 (pushed with the rest).
  int LoadXMLState(vtkPVXMLElement* element, vtkSMProxyLocator* locator) override;

protected:
  vtkSMIMUBaseStationProxy() = default;
  ~vtkSMIMUBaseStationProxy() override = default;

private:
  vtkSMIMUBaseStationProxy(const vtkSMIMUBaseStationProxy&) = delete;
  void operator=(const vtkSMIMUBaseStationProxy&) = delete;
};

#endif
