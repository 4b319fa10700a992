# Unit tests of the Core, one executable per stage, linking only that stage
# (and so, through the declared dependencies, the stages below it): a stage
# using one above it does not link. check_stage_dependencies.py checks the
# includes as well. Each test function is one ctest test (gtest_discover_tests).
find_package(GTest REQUIRED)
include(GoogleTest)

# imu_stage_tests(<stage> <library> <test sources...>): the tests of the stages
# below sim also link it, the virtual subject being their reference signal.
function (imu_stage_tests stage library)
  string(REPLACE "/" "_" _name "${stage}")
  add_executable("imu_${_name}_tests" ${ARGN})
  target_link_libraries("imu_${_name}_tests" PRIVATE ${library} GTest::gtest_main)
  if (stage MATCHES "^(conditioning|fusion|body|optical)$")
    target_link_libraries("imu_${_name}_tests" PRIVATE imu_sim)
  endif ()
  target_include_directories("imu_${_name}_tests" PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  target_compile_options("imu_${_name}_tests" PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
  target_compile_definitions("imu_${_name}_tests" PRIVATE
    "IMU_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\""
    "IMU_SHARED_DATA_DIR=\"${IMU_SHARED_DATA_DIR}\"")
  gtest_discover_tests("imu_${_name}_tests"
    WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}"
    PROPERTIES LABELS core
    DISCOVERY_TIMEOUT 60)
endfunction ()

imu_stage_tests(base imu_base
  base/test_FileIO.cpp base/test_JsonText.cpp base/test_SignalTable.cpp base/test_TimeSeries.cpp base/test_Text.cpp)
imu_stage_tests(io imu_io io/test_MotionBIDS.cpp io/test_Units.cpp io/test_C3D.cpp
  io/test_C3DSamples.cpp io/test_XsensMT.cpp io/test_APDM.cpp io/test_OpenSim.cpp)
imu_stage_tests(conditioning imu_conditioning conditioning/test_Butterworth.cpp conditioning/test_Calibration.cpp)
imu_stage_tests(fusion imu_fusion
  fusion/test_FusionClassic.cpp fusion/test_FusionTrust.cpp fusion/test_FusionTrustFast.cpp fusion/test_FusionVQF.cpp
  fusion/test_MagnetometerCheck.cpp)
imu_stage_tests(body imu_body body/test_FunctionalCalibration.cpp body/test_KneeAxis.cpp body/test_Skeleton.cpp body/test_Streaming.cpp body/test_BVH.cpp body/test_Camera.cpp)
imu_stage_tests(optical "imu_optical;imu_io" optical/test_GapFill.cpp optical/test_Comparison.cpp optical/test_MarkerAngles.cpp
  optical/test_MarkerAnglesPlugInGait.cpp optical/test_Overlay.cpp)
imu_stage_tests(sim imu_sim sim/test_VirtualSubject.cpp sim/test_VirtualSubjectPlacement.cpp)
imu_stage_tests(live "imu_live;imu_testing"
  live/test_LiveAssembler.cpp live/test_LiveDrivers.cpp live/test_LiveRecordingFaults.cpp live/test_LiveSession.cpp
  live/xbus/test_XBus.cpp live/xbus/test_XBusCapture.cpp live/trigno/test_Trigno.cpp
  live/trigno/test_TrignoProtocol.cpp)

# The layering itself: no stage includes a stage above it.
find_program(IMU_CHECK_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME core.stage_dependencies
  COMMAND "${IMU_CHECK_PYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/check_stage_dependencies.py" "${PROJECT_SOURCE_DIR}/Core")
set_tests_properties(core.stage_dependencies PROPERTIES LABELS core)

# USB: the unchanged libusb code path against MTi devices emulated by
# umockdev (imu_testing_usb). Each test runs in its own process with umockdev's
# preload library, which redirects /sys, /dev and the usbfs ioctls of libusb
# to the emulator (the same as running under umockdev-wrapper); without it
# the binaries exit 77. RESOURCE_LOCK: one emulation at a time; two umockdev
# testbeds side by side on the loaded machine once lost the preload's ioctl
# socket (errno 104).
if (TARGET imu_testing_usb AND IMU_UMOCKDEV_PRELOAD)
  foreach (_t IN ITEMS usb usb_fault)
    if (_t STREQUAL "usb")
      add_executable(imu_usb_tests live/usb/test_UsbXBus.cpp live/usb/test_UsbLiveSession.cpp
        live/usb/test_UsbSkeleton.cpp)
      set(_timeout 30)
    else ()
      # Faults of the live path (issue #11): 100 re-plugs in one session, a burst
      # of corrupted packets, a device hanging mid-handshake; a binary of its own
      # for its longer time limit (the 100 re-plugs take about 20 s).
      add_executable(imu_usb_fault_tests live/usb/test_UsbFaults.cpp)
      set(_timeout 120)
    endif ()
    target_link_libraries("imu_${_t}_tests" PRIVATE imu_live_usb imu_testing_usb PkgConfig::LIBUSB GTest::gtest)
    target_include_directories("imu_${_t}_tests" PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
    target_compile_options("imu_${_t}_tests" PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
    target_compile_definitions("imu_${_t}_tests" PRIVATE
      "IMU_USB_TEST_DIR=\"${CMAKE_CURRENT_SOURCE_DIR}/live/usb\"")
    gtest_discover_tests("imu_${_t}_tests"
      WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}"
      PROPERTIES LABELS usb
                 ENVIRONMENT "LD_PRELOAD=${IMU_UMOCKDEV_PRELOAD}"
                 SKIP_RETURN_CODE 77
                 TIMEOUT ${_timeout}
                 RESOURCE_LOCK imu_umockdev
      DISCOVERY_TIMEOUT 60)
  endforeach ()
  # The probe tool against the committed device description under
  # umockdev-run: it lists the device, and the handshake fails cleanly
  # (no ioctl emulation behind it: the first bulk OUT transfer errors).
  if (IMU_UMOCKDEV_RUN AND TARGET imu_usb_probe)
    add_test(NAME imu_usb_probe_lists_and_reports
      COMMAND sh -c "out=$(\"$0\" -d \"$1\" -- \"$2\" 0.1 2>&1); echo \"$out\"; \
echo \"$out\" | grep -q '^1 matching device' && \
echo \"$out\" | grep -q 'bus 001 address 002  2639:0003' && \
echo \"$out\" | grep -q 'USB XBus device (bus 1 address 2): sending GoToConfig failed'"
        "${IMU_UMOCKDEV_RUN}" "${CMAKE_CURRENT_SOURCE_DIR}/live/usb/mti30.umockdev" $<TARGET_FILE:imu_usb_probe>)
    set_tests_properties(imu_usb_probe_lists_and_reports PROPERTIES LABELS usb TIMEOUT 30)
  endif ()
elseif (TARGET imu_live_usb)
  add_test(NAME imu_usb_tests_need_umockdev
    COMMAND "${CMAKE_COMMAND}" -E echo "umockdev-1.0 not found: the USB tests are skipped")
  set_tests_properties(imu_usb_tests_need_umockdev PROPERTIES LABELS usb SKIP_REGULAR_EXPRESSION "skipped")
endif ()
