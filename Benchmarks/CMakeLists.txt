# Benchmarks (not tests): Google Benchmark executables over the Core algorithms.

# The live path (a plain executable, not Google Benchmark): 16 sensors at
# 1000 Hz through the simulated XBus driver, session and window.
add_executable(imu_bench_live bench_live.cpp)
target_link_libraries(imu_bench_live PRIVATE imu_core)
target_compile_options(imu_bench_live PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
# --usb: the same through 16 umockdev-emulated MTis and the libusb driver.
if (TARGET imu_testing_usb)
  target_link_libraries(imu_bench_live PRIVATE imu_testing_usb)
  target_compile_definitions(imu_bench_live PRIVATE IMU_BENCH_USB
    "IMU_UMOCKDEV_PRELOAD=\"${IMU_UMOCKDEV_PRELOAD}\"")
endif ()

find_package(benchmark QUIET)
if (NOT benchmark_FOUND)
  message(STATUS "Google Benchmark not found: Benchmarks/ not built")
  return ()
endif ()

# Orientation fusion: samples per second per core of every method on 9-axis data.
add_executable(imu_bench_fusion bench_fusion_speed.cpp)
target_link_libraries(imu_bench_fusion PRIVATE imu_core benchmark::benchmark)
target_compile_options(imu_bench_fusion PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
