# imu_core: the algorithms, free of VTK (C++17, Eigen, nlohmann_json).
# Every stage's mathematics lives here and is unit-tested without VTK; the
# VTK classes in Readers/, Filters/ and Sources/ are thin adapters over it.
# IMU_CORE_FILTER (a regular expression on file names) lets a developer build a
# subset of Core while other parts are being edited; the default builds all.
set(IMU_CORE_FILTER ".*" CACHE STRING "Regex selecting Core sources and tests to build")
file(GLOB imu_core_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
list(FILTER imu_core_sources INCLUDE REGEX "${IMU_CORE_FILTER}")
add_library(imu_core STATIC ${imu_core_sources})
target_include_directories(imu_core PUBLIC
  "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>")
find_package(Threads REQUIRED)
# Threads: the live drivers (imu/Live.h) stream from worker threads.
target_link_libraries(imu_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads)
target_compile_options(imu_core PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
set_target_properties(imu_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
install(TARGETS imu_core EXPORT IMUMotionCapture ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}")

if (BUILD_TESTING)
  find_package(GTest REQUIRED)
  file(GLOB imu_core_tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/tests/*.cpp")
  list(FILTER imu_core_tests INCLUDE REGEX "${IMU_CORE_FILTER}")
  add_executable(imu_core_tests ${imu_core_tests})
  target_link_libraries(imu_core_tests PRIVATE imu_core GTest::gtest_main)
  target_compile_definitions(imu_core_tests PRIVATE
    "IMU_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\""
    "IMU_SHARED_DATA_DIR=\"${IMU_SHARED_DATA_DIR}\"")
  include(GoogleTest)
  gtest_discover_tests(imu_core_tests
    WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}"
    PROPERTIES LABELS core
    DISCOVERY_TIMEOUT 60)
endif ()

# imu_usb: the libusb-1.0 driver of the live base station (imu/UsbXBus.h),
# kept apart so the rest of Core does not depend on libusb; its tests run the
# unchanged libusb code path against devices emulated by umockdev.
if (EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/usb/CMakeLists.txt")
  add_subdirectory(usb)
endif ()

# Command-line tools (imu_trigno_emulator: try the Trigno mode without hardware).
if (EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/tools/CMakeLists.txt")
  add_subdirectory(tools)
endif ()
