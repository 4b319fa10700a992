# Command-line tools over the Core that need no VTK; they land in <build>/bin
# (CMAKE_RUNTIME_OUTPUT_DIRECTORY), where the pvpython tests look for them.

# imu_trigno_emulator: a Delsys Trigno Control Utility emulator on loopback
# (imu::live::TrignoEmulator), so the Trigno mode of the base station can be
# tried, demonstrated and tested without the hardware.
add_executable(imu_trigno_emulator imu_trigno_emulator.cpp)
target_link_libraries(imu_trigno_emulator PRIVATE imu_testing)

# imu_usb_probe: lists the matching USB devices and streams for N seconds.
if (TARGET imu_live_usb)
  add_executable(imu_usb_probe imu_usb_probe.cpp)
  target_link_libraries(imu_usb_probe PRIVATE imu_live_usb)
endif ()

foreach (_tool IN ITEMS imu_trigno_emulator imu_usb_probe)
  if (TARGET ${_tool})
    target_compile_options(${_tool} PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
    set_target_properties(${_tool} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR}")
    install(TARGETS ${_tool} RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
  endif ()
endforeach ()
