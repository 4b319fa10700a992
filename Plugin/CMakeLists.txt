# The IMUMotionCapture ParaView plugin: the VTK modules built at the top level plus
# one server-manager XML per stage, kept beside the classes they describe, the
# plugin's own server-manager proxy (ServerManager/) and, where ParaView has a
# GUI, its Qt component (Qt/).
# One server-manager XML per proxy, named after it, beside its class.
set(imu_sm_xmls_Common IMUBodyMeasures.xml # shared properties (base proxies)
  IMUPointsFromTable.xml)
set(imu_sm_xmls_Readers MotionBIDSReader.xml MotionBIDSWriter.xml XBusCaptureReader.xml C3DReader.xml
  TRCReader.xml XsensMTReader.xml APDMReader.xml
  OpenSimWriter.xml BVHWriter.xml)
set(imu_sm_xmls_Filters IMUButterworthFilter.xml IMUCalibration.xml IMUOrientationFusion.xml
  IMUSkeleton.xml IMUGapFill.xml IMUOpticalComparison.xml IMUMarkerAngles.xml
  IMUOpticalOverlay.xml)
set(imu_sm_xmls_Sources IMUBaseStation.xml IMUVirtualSubject.xml)
set(imu_sm_xmls)
foreach (_dir IN LISTS IMU_MODULE_DIRS)
  foreach (_xml IN LISTS "imu_sm_xmls_${_dir}")
    list(APPEND imu_sm_xmls "${PROJECT_SOURCE_DIR}/${_dir}/${_xml}")
  endforeach ()
endforeach ()

set(imu_ui_interfaces)
set(imu_ui_sources)
if (PARAVIEW_USE_QT)
  # Views downstream of a live source follow it (see Qt/pqIMULiveFollower.h).
  paraview_plugin_add_auto_start(
    CLASS_NAME pqIMULiveFollower
    STARTUP onStartup
    SHUTDOWN onShutdown
    INTERFACES _imu_follower_interface
    SOURCES _imu_follower_sources)
  list(APPEND imu_ui_interfaces ${_imu_follower_interface})
  list(APPEND imu_ui_sources
    ${_imu_follower_sources}
    "${CMAKE_CURRENT_SOURCE_DIR}/Qt/pqIMULiveFollower.cxx"
    "${CMAKE_CURRENT_SOURCE_DIR}/Qt/pqIMULiveFollower.h")
  # First looks: the figure as tubes, joint-angle charts with the main angles (Qt/pqIMUDisplayDefaults.h).
  paraview_plugin_add_auto_start(
    CLASS_NAME pqIMUDisplayDefaults
    STARTUP onStartup
    SHUTDOWN onShutdown
    INTERFACES _imu_display_interface
    SOURCES _imu_display_sources)
  list(APPEND imu_ui_interfaces ${_imu_display_interface})
  list(APPEND imu_ui_sources
    ${_imu_display_sources}
    "${CMAKE_CURRENT_SOURCE_DIR}/Qt/pqIMUDisplayDefaults.cxx"
    "${CMAKE_CURRENT_SOURCE_DIR}/Qt/pqIMUDisplayDefaults.h")
  # The "IMU Session" dock panel and the camera toolbar; what their buttons do is Python
  # (imumocap.gui, run through Qt/pqIMUPython).
  paraview_plugin_add_dock_window(
    CLASS_NAME pqIMUSessionPanel
    DOCK_AREA Right
    INTERFACES _imu_panel_interface
    SOURCES _imu_panel_sources)
  paraview_plugin_add_toolbar(
    CLASS_NAME pqIMUCameraToolbar
    INTERFACES _imu_toolbar_interface
    SOURCES _imu_toolbar_sources)
  # IMUSkeleton's body measures and sensor mapping as tables (Filters/IMUSkeleton.xml).
  paraview_plugin_add_property_widget(
    KIND GROUP_WIDGET
    TYPE "imu_body_measures"
    CLASS_NAME pqIMUBodyMeasuresWidget
    INTERFACES _imu_body_interface
    SOURCES _imu_body_sources)
  paraview_plugin_add_property_widget(
    KIND WIDGET
    TYPE "imu_sensor_mapping"
    CLASS_NAME pqIMUSensorMappingWidget
    INTERFACES _imu_mapping_interface
    SOURCES _imu_mapping_sources)
  # A number's unit beside its editor (the label stays the Python name; Qt/pqIMUUnitWidget.h).
  paraview_plugin_add_property_widget(
    KIND WIDGET
    TYPE "imu_unit"
    CLASS_NAME pqIMUUnitWidget
    INTERFACES _imu_unit_interface
    SOURCES _imu_unit_sources)
  list(APPEND imu_ui_interfaces ${_imu_panel_interface} ${_imu_toolbar_interface}
    ${_imu_body_interface} ${_imu_mapping_interface} ${_imu_unit_interface})
  list(APPEND imu_ui_sources
    ${_imu_panel_sources}
    ${_imu_toolbar_sources}
    ${_imu_body_sources}
    ${_imu_mapping_sources}
    ${_imu_unit_sources}
    "${CMAKE_CURRENT_SOURCE_DIR}/Qt/pqIMUUnitWidget.cxx"
    "${CMAKE_CURRENT_SOURCE_DIR}/Qt/pqIMUUnitWidget.h"
    "${CMAKE_CURRENT_SOURCE_DIR}/Qt/pqIMUBodyMeasuresWidget.cxx"
    "${CMAKE_CURRENT_SOURCE_DIR}/Qt/pqIMUBodyMeasuresWidget.h"
    "${CMAKE_CURRENT_SOURCE_DIR}/Qt/pqIMUSensorMappingWidget.cxx"
    "${CMAKE_CURRENT_SOURCE_DIR}/Qt/pqIMUSensorMappingWidget.h"
    "${CMAKE_CURRENT_SOURCE_DIR}/Qt/pqIMUSessionPanel.cxx"
    "${CMAKE_CURRENT_SOURCE_DIR}/Qt/pqIMUSessionPanel.h"
    "${CMAKE_CURRENT_SOURCE_DIR}/Qt/pqIMUCameraToolbar.cxx"
    "${CMAKE_CURRENT_SOURCE_DIR}/Qt/pqIMUCameraToolbar.h"
    "${CMAKE_CURRENT_SOURCE_DIR}/Qt/pqIMUPython.cxx"
    "${CMAKE_CURRENT_SOURCE_DIR}/Qt/pqIMUPython.h")
endif ()

paraview_add_plugin(IMUMotionCapture
  VERSION "${PROJECT_VERSION}"
  MODULES ${imu_vtk_modules} ${imu_sm_modules}
  SERVER_MANAGER_XML ${imu_sm_xmls}
  UI_INTERFACES ${imu_ui_interfaces}
  SOURCES ${imu_ui_sources}
  # The help pages of every proxy, built from the XML's Documentation elements
  # (Help > and the "?" button of each panel); needs Qt's help tools and
  # xmlpatterns (qttools5-dev, qtxmlpatterns5-dev-tools in Scripts/setup.sh).
  XML_DOCUMENTATION ON)
if (PARAVIEW_USE_QT)
  target_include_directories(IMUMotionCapture PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/Qt")
  target_link_libraries(IMUMotionCapture PRIVATE VTK::GUISupportQt VTK::PythonInterpreter
    ParaView::pqApplicationComponents)
  # Where the panel finds the imumocap package: the build tree's, or the installed one.
  target_compile_definitions(IMUMotionCapture PRIVATE
    "IMU_PYTHON_BUILD_DIR=\"${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/python3/dist-packages\""
    "IMU_PYTHON_INSTALL_DIR=\"${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/python3/dist-packages\"")
endif ()
