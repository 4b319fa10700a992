# IMU::ServerManager: the plugin's own server-manager proxy classes (client
# side, not Python-wrapped: scripts reach them through paraview.simple).
vtk_module_add_module(IMU::ServerManager
  CLASSES vtkSMIMUBaseStationProxy)
