# The algorithms, free of VTK (C++17, Eigen, nlohmann_json), one library per
# pipeline stage. Each stage may use the stages below it and no stage above
# (Core/README.md; Core/tests/check_stage_dependencies.py checks the includes):
#
#   base < io < conditioning < fusion < body < sim < live (xbus, trigno) < usb < testing
#
# include/imu/<stage>/, src/<stage>/ and tests/<stage>/ mirror each other.
# imu_core bundles the stages the VTK layer uses; imu_usb (the libusb driver)
# and imu_testing_usb (the MTi emulated on umockdev) exist when their system
# libraries were found, and the rest asks if(TARGET ...); imu_testing (the
# Trigno emulator) is for the tests and tools only.

find_package(Threads REQUIRED)

# imu_stage(<stage> SOURCES ... DEPENDS ...): library imu_<stage> of src/<stage>/*.
function (imu_stage stage)
  cmake_parse_arguments(_s "" "" "SOURCES;DEPENDS;PRIVATE" ${ARGN})
  string(REPLACE "/" "_" _name "${stage}")
  add_library("imu_${_name}" STATIC ${_s_SOURCES})
  target_include_directories("imu_${_name}" PUBLIC "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>")
  target_link_libraries("imu_${_name}" PUBLIC ${_s_DEPENDS} PRIVATE ${_s_PRIVATE})
  target_compile_options("imu_${_name}" PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
  set_target_properties("imu_${_name}" PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction ()

imu_stage(base
  SOURCES src/base/EntryList.cpp src/base/Error.cpp src/base/FileIO.cpp src/base/JsonText.cpp src/base/LiveWindow.cpp
          src/base/Text.cpp src/base/TimeSeries.cpp
  DEPENDS Eigen3::Eigen nlohmann_json::nlohmann_json)
# libxml2 reads OpenSense's IMU mapping XML (the Xsens reader), HDF5 APDM's .h5 (Debian's
# libhdf5-dev has no CMake package: pkg-config).
find_package(LibXml2 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IMU_HDF5 REQUIRED IMPORTED_TARGET hdf5)
imu_stage(io
  SOURCES src/io/MotionBIDS.cpp src/io/MotionBIDSAppender.cpp src/io/Units.cpp src/io/C3D.cpp
    src/io/TRC.cpp src/io/XsensMT.cpp src/io/OpenSim.cpp src/io/SensorMapping.cpp src/io/APDM.cpp
  DEPENDS imu_base
  PRIVATE LibXml2::LibXml2 PkgConfig::IMU_HDF5)
imu_stage(conditioning
  SOURCES src/conditioning/Butterworth.cpp src/conditioning/Calibration.cpp src/conditioning/CalibrationJson.cpp
  DEPENDS imu_base)
imu_stage(fusion
  SOURCES src/fusion/Fusion.cpp src/fusion/FusionClassic.cpp src/fusion/FusionTrust.cpp src/fusion/FusionVQF.cpp
          src/fusion/FusionVQFOffline.cpp src/fusion/MagnetometerCheck.cpp src/fusion/OrientationStream.cpp
  DEPENDS imu_conditioning)
imu_stage(body
  SOURCES src/body/BodyModel.cpp src/body/BodyRotation.cpp src/body/Camera.cpp src/body/KneeAxis.cpp src/body/Skeleton.cpp
          src/body/SkeletonKneeAxis.cpp
          src/body/SkeletonFunctional.cpp
          src/body/SkeletonStream.cpp src/body/BVH.cpp
  DEPENDS imu_fusion)
imu_stage(optical
  SOURCES src/optical/GapFill.cpp src/optical/Comparison.cpp src/optical/MarkerAngles.cpp
          src/optical/Overlay.cpp
  DEPENDS imu_body)
imu_stage(sim
  SOURCES src/sim/VirtualSubject.cpp
  DEPENDS imu_body)
# Threads: the live drivers stream from worker threads.
imu_stage(live
  SOURCES src/live/Live.cpp src/live/LiveSession.cpp src/live/LiveDrivers.cpp
          src/live/Socket.cpp src/live/xbus/XBus.cpp src/live/xbus/XBusCapture.cpp
          src/live/SessionRecorder.cpp src/live/SessionCapture.cpp
          src/live/trigno/TrignoProtocol.cpp src/live/trigno/Trigno.cpp
  DEPENDS imu_io imu_sim Threads::Threads)

add_library(imu_core INTERFACE)
target_link_libraries(imu_core INTERFACE imu_base imu_io imu_conditioning imu_fusion imu_body imu_optical imu_sim
  imu_live)
install(TARGETS imu_core imu_base imu_io imu_conditioning imu_fusion imu_body imu_optical imu_sim imu_live
  EXPORT IMUMotionCapture ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}")

# imu_usb: the live base station over native USB (imu/live/usb/UsbXBus.h),
# with libusb-1.0, kept apart so the rest does not depend on libusb.
find_package(PkgConfig)
if (PkgConfig_FOUND)
  pkg_check_modules(LIBUSB IMPORTED_TARGET libusb-1.0)
  pkg_check_modules(UMOCKDEV IMPORTED_TARGET umockdev-1.0)
endif ()
if (LIBUSB_FOUND)
  imu_stage(live/usb
    SOURCES src/live/usb/UsbXBus.cpp
    DEPENDS imu_live
    PRIVATE PkgConfig::LIBUSB)
  add_library(imu_usb ALIAS imu_live_usb)
endif ()

# imu_testing: the emulators of the devices, for the tests, the benchmarks
# and the emulator tools; not part of imu_core, headers in src/testing/ (not
# public). The Delsys Trigno server emulator always; the MTi emulated on
# umockdev (imu_testing_usb) when libusb and umockdev were found.
imu_stage(testing
  SOURCES src/testing/TrignoEmulator.cpp
  DEPENDS imu_live)
target_include_directories(imu_testing PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/src/testing")
if (TARGET imu_live_usb AND UMOCKDEV_FOUND)
  imu_stage(testing_usb
    SOURCES src/testing/XBusEmulator.cpp
    DEPENDS imu_testing imu_live_usb PkgConfig::UMOCKDEV)
  find_library(IMU_UMOCKDEV_PRELOAD NAMES libumockdev-preload.so.0 libumockdev-preload.so
    DOC "umockdev's preload library (the USB tests run with it in LD_PRELOAD)")
  find_program(IMU_UMOCKDEV_RUN NAMES umockdev-run)
endif ()

add_subdirectory(tools)

if (BUILD_TESTING)
  add_subdirectory(tests)
endif ()
