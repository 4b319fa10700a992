# Tests of the VTK/ParaView layer. Every Testing/Python/test_*.py runs in pvpython,
# every Testing/Python/pvbatch_*.py in pvbatch; both need an X display (the whole
# ctest run is wrapped in xvfb-run by Scripts/test.sh). A script exits 0 on
# success, non-zero on failure, and 77 when a prerequisite is missing (skipped).
# They share one X server and its GLX context, and two renderers on it at once
# have aborted (seen here); RESOURCE_LOCK runs them one at a time while the C++
# tests still run in parallel.
find_program(IMU_PVPYTHON NAMES pvpython REQUIRED)
# The system python3 runs the GUI tests and display_retry.py (which reruns a
# test the X server refused to connect, see there).
find_program(IMU_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(IMU_PVBATCH NAMES pvbatch REQUIRED)

set(imu_test_env
  "PYTHONPATH=${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/python3/dist-packages:${CMAKE_CURRENT_SOURCE_DIR}/Python"
  "IMU_PLUGIN=$<TARGET_FILE:IMUMotionCapture>"
  "IMU_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  "IMU_BUILD_DIR=${CMAKE_BINARY_DIR}"
  "IMU_SHARED_DATA_DIR=${IMU_SHARED_DATA_DIR}"
  "IMU_TEST_OUTPUT=${CMAKE_CURRENT_BINARY_DIR}/output")
file(MAKE_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}/output")

file(GLOB imu_pvpython_tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/Python/test_*.py")
foreach (_test IN LISTS imu_pvpython_tests)
  get_filename_component(_name "${_test}" NAME_WE)
  add_test(NAME "pvpython.${_name}" COMMAND "${IMU_SYSTEM_PYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/display_retry.py"
    "${IMU_PVPYTHON}" --force-offscreen-rendering "${_test}")
  set_tests_properties("pvpython.${_name}" PROPERTIES
    ENVIRONMENT "${imu_test_env}" SKIP_RETURN_CODE 77 LABELS pvpython TIMEOUT 600
    RESOURCE_LOCK imu_x_display)
endforeach ()

file(GLOB imu_pvbatch_tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/Python/pvbatch_*.py")
foreach (_test IN LISTS imu_pvbatch_tests)
  get_filename_component(_name "${_test}" NAME_WE)
  add_test(NAME "pvbatch.${_name}" COMMAND "${IMU_SYSTEM_PYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/display_retry.py"
    "${IMU_PVBATCH}" --force-offscreen-rendering "${_test}")
  set_tests_properties("pvbatch.${_name}" PROPERTIES
    ENVIRONMENT "${imu_test_env}" SKIP_RETURN_CODE 77 LABELS pvbatch TIMEOUT 600
    RESOURCE_LOCK imu_x_display)
endforeach ()

# GUI tests (Testing/GUI/test_*.py): the ParaView GUI itself on a private Xvfb
# display of the test's own (so no RESOURCE_LOCK), driven by ParaView's test
# options (--script, --state, --test-script) and checked on screenshots; run by
# the system python3 (numpy, Pillow). Skipped (77) without the GUI or Xvfb.
file(GLOB imu_gui_tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/GUI/test_*.py")
foreach (_test IN LISTS imu_gui_tests)
  get_filename_component(_name "${_test}" NAME_WE)
  add_test(NAME "gui.${_name}" COMMAND "${IMU_SYSTEM_PYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/display_retry.py"
    "${IMU_SYSTEM_PYTHON}" "${_test}")
  set_tests_properties("gui.${_name}" PROPERTIES
    ENVIRONMENT "${imu_test_env};IMU_GUI_TEST_OUTPUT=${CMAKE_CURRENT_BINARY_DIR}/output/${_name}"
    SKIP_RETURN_CODE 77 LABELS gui TIMEOUT 600)  # test_session_panel: 2 min idle, 4.5 min beside the fuzzers
endforeach ()

add_subdirectory(Cxx)

# Fuzz targets (Testing/Fuzz/README.md): replay drivers run the committed seeds,
# the regressions and mutations of them; the short libFuzzer runs use the clang
# fuzz build that Scripts/setup.sh makes (Scripts/fuzz.sh build).
add_subdirectory(Fuzz)
