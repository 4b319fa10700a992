# Command-line tools over imu_core that need no VTK.
# imu_trigno_emulator: a Delsys Trigno Control Utility emulator on loopback
# (imu::live::TrignoEmulator), so the Trigno mode of the base station can be
# tried, demonstrated and tested without the hardware. It lands in
# <build>/bin (CMAKE_RUNTIME_OUTPUT_DIRECTORY), where the pvpython test
# Testing/Python/test_base_station_trigno.py looks for it.
# IMU_CORE_FILTER may leave out the Core sources it needs: then it is skipped.
set(_imu_tools_found ${imu_core_sources})
list(FILTER _imu_tools_found INCLUDE REGEX "/(Trigno|Live)\\.cpp$")
list(LENGTH _imu_tools_found _imu_tools_count)
if (NOT _imu_tools_count EQUAL 2)
  message(STATUS "Core/tools: imu_trigno_emulator skipped (IMU_CORE_FILTER leaves out Trigno.cpp or Live.cpp)")
  return ()
endif ()

add_executable(imu_trigno_emulator imu_trigno_emulator.cpp)
target_link_libraries(imu_trigno_emulator PRIVATE imu_core)
target_compile_options(imu_trigno_emulator PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
set_target_properties(imu_trigno_emulator PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR}")
install(TARGETS imu_trigno_emulator RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
