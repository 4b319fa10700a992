# IMUMotionCapture: inertial motion capture for biomechanics, as a ParaView plugin.
cmake_minimum_required(VERSION 3.16)
project(IMUMotionCapture VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if (NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif ()

include(GNUInstallDirs)
include(CTest)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
set(IMU_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
  "Folder of the shared reference recordings (optional; tests that need it skip without it)")

# 1. The VTK-free algorithm library (plain C++17 + Eigen) and its unit tests.
add_subdirectory(Core)

# 2. The VTK/ParaView layer: thin adapters over Core.
# All components: the GUI part (Plugin/Qt) links ParaView's pq* libraries,
# whose link interfaces reach most of VTK (rendering, IO, Qt), and only a full
# find_package runs the find-package helpers those targets need.
find_package(ParaView 5.10 REQUIRED)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR}")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")

set(imu_module_files)
# IMU_MODULE_DIRS lets a developer build a subset while other parts are being edited.
set(IMU_MODULE_DIRS "Common;Readers;Filters;Sources" CACHE STRING "Folders with VTK modules to build")
foreach (_dir IN LISTS IMU_MODULE_DIRS)
  if (EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${_dir}/vtk.module")
    list(APPEND imu_module_files "${CMAKE_CURRENT_SOURCE_DIR}/${_dir}/vtk.module")
  endif ()
endforeach ()
vtk_module_scan(
  MODULE_FILES ${imu_module_files}
  PROVIDES_MODULES imu_vtk_modules
  WANT_BY_DEFAULT ON
  HIDE_MODULES_FROM_CACHE ON)
set(BUILD_SHARED_LIBS ON)
vtk_module_build(
  MODULES ${imu_vtk_modules}
  INSTALL_EXPORT IMUMotionCapture
  HEADERS_DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/IMUMotionCapture")

# The plugin's own server-manager proxies (client side; not Python-wrapped).
vtk_module_scan(
  MODULE_FILES "${CMAKE_CURRENT_SOURCE_DIR}/Plugin/ServerManager/vtk.module"
  PROVIDES_MODULES imu_sm_modules
  WANT_BY_DEFAULT ON
  HIDE_MODULES_FROM_CACHE ON)
vtk_module_build(
  MODULES ${imu_sm_modules}
  PACKAGE IMUMotionCaptureServerManager
  INSTALL_EXPORT IMUMotionCaptureServerManager
  HEADERS_DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/IMUMotionCapture")

# Python wrapping so scripts can `import imumocap` (the plugin's classes).
vtk_module_wrap_python(
  MODULES ${imu_vtk_modules}
  TARGET IMUMotionCapture::PythonModules
  PYTHON_PACKAGE imumocap
  MODULE_DESTINATION "${CMAKE_INSTALL_LIBDIR}/python3/dist-packages"
  LIBRARY_DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  BUILD_STATIC OFF
  INSTALL_HEADERS OFF
  INSTALL_EXPORT IMUMotionCapture)
# The package's pure-Python modules (Python/imumocap/: the pipeline helpers of
# the scripts and tests, the Motion-BIDS writing of the converters), copied
# next to the wrapped ones; configure_file re-runs CMake when one changes.
file(GLOB _imu_python_modules CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/Python/imumocap/*.py")
foreach (_imu_py_file IN LISTS _imu_python_modules)
  get_filename_component(_imu_py_name "${_imu_py_file}" NAME)
  configure_file("${_imu_py_file}"
    "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/python3/dist-packages/imumocap/${_imu_py_name}" COPYONLY)
endforeach ()
install(FILES ${_imu_python_modules} DESTINATION "${CMAKE_INSTALL_LIBDIR}/python3/dist-packages/imumocap")
# Where this build and its sources are (imumocap.pipeline finds the plugin and Data/).
file(WRITE "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/python3/dist-packages/imumocap/_build.py"
  "\"\"\"Written by CMake: the trees of the build that made this package.\"\"\"\n"
  "SOURCE_DIR = r\"${CMAKE_CURRENT_SOURCE_DIR}\"\nBUILD_DIR = r\"${CMAKE_BINARY_DIR}\"\n")
# The package's __init__.py (imports every wrapped module).
file(WRITE "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/python3/dist-packages/imumocap/__init__.py"
  "\"\"\"Python access to the IMUMotionCapture VTK classes.\"\"\"\n")
foreach (_imu_module IN LISTS imu_vtk_modules)
  get_property(_imu_library_name TARGET "${_imu_module}" PROPERTY OUTPUT_NAME)
  string(REPLACE "::" "" _imu_py "${_imu_module}")
  file(APPEND "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/python3/dist-packages/imumocap/__init__.py"
    "from .${_imu_py} import *\n")
endforeach ()

# 3. The ParaView plugin. paraview.plugin lives at the top level (the design card);
# ParaView 5.11's paraview_plugin_build() would add_subdirectory() the folder that
# holds it, which is this very folder and fails ("binary directory already used").
# So after scanning the top-level file we point the plugin's build folder at Plugin/
# (the global property paraview_plugin_scan() records), which holds its CMakeLists.txt.
paraview_plugin_scan(
  PLUGIN_FILES "${CMAKE_CURRENT_SOURCE_DIR}/paraview.plugin"
  PROVIDES_PLUGINS imu_plugins
  ENABLE_BY_DEFAULT ON
  HIDE_PLUGINS_FROM_CACHE ON)
set_property(GLOBAL PROPERTY "_paraview_plugin_IMUMotionCapture_file"
  "${CMAKE_CURRENT_SOURCE_DIR}/Plugin/CMakeLists.txt")
paraview_plugin_build(
  RUNTIME_DESTINATION "${CMAKE_INSTALL_BINDIR}"
  LIBRARY_DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  LIBRARY_SUBDIRECTORY "paraview-plugins"
  PLUGINS ${imu_plugins}
  AUTOLOAD ${imu_plugins})

if (BUILD_TESTING AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/Testing/CMakeLists.txt")
  add_subdirectory(Testing)
endif ()
if (EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/Benchmarks/CMakeLists.txt")
  add_subdirectory(Benchmarks)
endif ()
