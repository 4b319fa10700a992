# imu_usb: the live base station over native USB (imu/UsbXBus.h), with
# libusb-1.0; its tests emulate Xsens MTi devices with umockdev so the
# unchanged libusb code path runs without hardware (and without root).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)

# IMU_CORE_FILTER may leave out the Core sources this folder links against:
# then it is skipped (a developer building another part is not stopped here).
function (imu_usb_core_has out)
  set(_all TRUE)
  foreach (_name IN LISTS ARGN)
    set(_found ${imu_core_sources})
    list(FILTER _found INCLUDE REGEX "/${_name}\\.cpp$")
    if (NOT _found)
      set(_all FALSE)
    endif ()
  endforeach ()
  set(${out} ${_all} PARENT_SCOPE)
endfunction ()
imu_usb_core_has(_imu_usb_core_ok XBus Live)
if (NOT _imu_usb_core_ok)
  message(STATUS "Core/usb skipped: IMU_CORE_FILTER leaves out XBus.cpp or Live.cpp")
  return ()
endif ()

add_library(imu_usb STATIC UsbXBus.cpp)
target_link_libraries(imu_usb PUBLIC imu_core PRIVATE PkgConfig::LIBUSB)
target_compile_options(imu_usb PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
set_target_properties(imu_usb PROPERTIES POSITION_INDEPENDENT_CODE ON)

# imu_usb_probe: lists the matching devices and streams for N seconds.
add_executable(imu_usb_probe imu_usb_probe.cpp)
target_link_libraries(imu_usb_probe PRIVATE imu_usb)
target_compile_options(imu_usb_probe PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)

pkg_check_modules(UMOCKDEV IMPORTED_TARGET umockdev-1.0)
if (UMOCKDEV_FOUND)
  # The emulated MTi (also used by the live-session benchmark).
  add_library(imu_usb_emulator STATIC tests/XBusEmulator.cpp)
  target_include_directories(imu_usb_emulator PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/tests")
  target_link_libraries(imu_usb_emulator PUBLIC PkgConfig::UMOCKDEV)
  target_compile_options(imu_usb_emulator PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
  find_library(IMU_UMOCKDEV_PRELOAD NAMES libumockdev-preload.so.0 libumockdev-preload.so
    DOC "umockdev's preload library (the tests run with it in LD_PRELOAD)")
endif ()

if (BUILD_TESTING)
  if (UMOCKDEV_FOUND AND IMU_UMOCKDEV_PRELOAD)
    set(_imu_usb_tests tests/test_UsbXBus.cpp)
    # End to end through the live session (needs those Core sources).
    imu_usb_core_has(_imu_usb_session_ok LiveSession MotionBIDS Units XBusCapture)
    if (_imu_usb_session_ok)
      list(APPEND _imu_usb_tests tests/test_UsbLiveSession.cpp)
    else ()
      message(STATUS "Core/usb: test_UsbLiveSession skipped (IMU_CORE_FILTER leaves out its Core sources)")
    endif ()
    # ... and on to the skeleton: the virtual subject streamed by 16 emulated
    # MTis, joint angles against its ground truth.
    imu_usb_core_has(_imu_usb_skeleton_ok LiveSession MotionBIDS Units XBusCapture Skeleton KneeAxis Butterworth
      TimeSeries BodyModel BodyRotation VirtualSubject)
    if (_imu_usb_skeleton_ok)
      list(APPEND _imu_usb_tests tests/test_UsbSkeleton.cpp)
    else ()
      message(STATUS "Core/usb: test_UsbSkeleton skipped (IMU_CORE_FILTER leaves out its Core sources)")
    endif ()
    add_executable(imu_usb_tests ${_imu_usb_tests})
    target_link_libraries(imu_usb_tests PRIVATE imu_usb imu_usb_emulator PkgConfig::LIBUSB GTest::gtest)
    target_compile_options(imu_usb_tests PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
    target_compile_definitions(imu_usb_tests PRIVATE "IMU_USB_TEST_DIR=\"${CMAKE_CURRENT_SOURCE_DIR}/tests\"")
    # Each test runs in its own process with umockdev's preload library, which
    # redirects /sys, /dev and the usbfs ioctls of libusb to the emulator (the
    # same as running under umockdev-wrapper). Without it the binary exits 77.
    # RESOURCE_LOCK: one emulation at a time; two umockdev testbeds side by side
    # on the loaded machine once lost the preload's ioctl socket (errno 104).
    gtest_discover_tests(imu_usb_tests
      WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}"
      PROPERTIES LABELS usb
                 ENVIRONMENT "LD_PRELOAD=${IMU_UMOCKDEV_PRELOAD}"
                 SKIP_RETURN_CODE 77
                 TIMEOUT 30
                 RESOURCE_LOCK imu_umockdev
      DISCOVERY_TIMEOUT 60)
    # Faults of the live path (issue #11): 100 re-plugs in one session, a
    # burst of corrupted packets, a device hanging mid-handshake; a binary of
    # its own for its longer time limit (the 100 re-plugs take about 20 s).
    if (_imu_usb_session_ok)
      add_executable(imu_usb_fault_tests tests/test_UsbFaults.cpp)
      target_link_libraries(imu_usb_fault_tests PRIVATE imu_usb imu_usb_emulator PkgConfig::LIBUSB GTest::gtest)
      target_compile_options(imu_usb_fault_tests PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
      gtest_discover_tests(imu_usb_fault_tests
        WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}"
        PROPERTIES LABELS usb
                   ENVIRONMENT "LD_PRELOAD=${IMU_UMOCKDEV_PRELOAD}"
                   SKIP_RETURN_CODE 77
                   TIMEOUT 120
                   RESOURCE_LOCK imu_umockdev
        DISCOVERY_TIMEOUT 60)
    endif ()
    # The probe tool against the committed device description under
    # umockdev-run: it lists the device, and the handshake fails cleanly
    # (no ioctl emulation behind it: the first bulk OUT transfer errors).
    find_program(IMU_UMOCKDEV_RUN umockdev-run)
    if (IMU_UMOCKDEV_RUN)
      add_test(NAME imu_usb_probe_lists_and_reports
        COMMAND sh -c "out=$(\"$0\" -d \"$1\" -- \"$2\" 0.1 2>&1); echo \"$out\"; \
echo \"$out\" | grep -q '^1 matching device' && \
echo \"$out\" | grep -q 'bus 001 address 002  2639:0003' && \
echo \"$out\" | grep -q 'USB XBus device (bus 1 address 2): sending GoToConfig failed'"
          "${IMU_UMOCKDEV_RUN}" "${CMAKE_CURRENT_SOURCE_DIR}/tests/mti30.umockdev" $<TARGET_FILE:imu_usb_probe>)
      set_tests_properties(imu_usb_probe_lists_and_reports PROPERTIES LABELS usb TIMEOUT 30)
    endif ()
  else ()
    add_test(NAME imu_usb_tests_need_umockdev
      COMMAND "${CMAKE_COMMAND}" -E echo "umockdev-1.0 not found: the USB tests are skipped")
    set_tests_properties(imu_usb_tests_need_umockdev PROPERTIES LABELS usb SKIP_REGULAR_EXPRESSION "skipped")
  endif ()
endif ()
