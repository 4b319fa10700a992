# Fuzz targets of every parser of the project (Testing/Fuzz/README.md).
#
# Two ways in:
# 1. Stand-alone (Scripts/fuzz.sh configures it with clang into build-fuzz/):
#    this folder is the top-level project, Core is added from ../../Core
#    (no VTK), everything is built with -fsanitize=address,undefined and
#    coverage instrumentation, and each target links libFuzzer: fuzz_<name>.
#    ctest there runs the short fuzz runs (label fuzz).
# 2. From the project's own build (add_subdirectory(Testing/Fuzz), any
#    compiler): only the replay drivers imu_fuzz_replay_<name> (no libFuzzer),
#    and tests that run the seeds, the regressions and a few hundred
#    mutations of each through them (label fuzz), plus, when a fuzz build
#    exists (IMU_FUZZ_BUILD_DIR), the short libFuzzer runs from it
#    (Scripts/fuzz.sh short; they build nothing themselves).
cmake_minimum_required(VERSION 3.16)

if (CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  project(IMUMotionCaptureFuzz LANGUAGES C CXX)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  if (NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
  endif ()
  include(GNUInstallDirs)
  option(IMU_FUZZ_LIBFUZZER "Link the targets with libFuzzer (needs clang)" ON)
  set(IMU_FUZZ_SANITIZERS "address,undefined" CACHE STRING "Sanitizers of the fuzz build (-fsanitize=...)")
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(Threads REQUIRED)
  set(_imu_fuzz_flags -fno-omit-frame-pointer)
  if (IMU_FUZZ_SANITIZERS)
    # Every report aborts, so libFuzzer keeps the input that caused it.
    list(APPEND _imu_fuzz_flags -fsanitize=${IMU_FUZZ_SANITIZERS} -fno-sanitize-recover=all)
    add_link_options(-fsanitize=${IMU_FUZZ_SANITIZERS})
  endif ()
  if (IMU_FUZZ_LIBFUZZER)
    if (NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
      message(FATAL_ERROR "IMU_FUZZ_LIBFUZZER needs clang (configure with CXX=clang++, see Scripts/fuzz.sh)")
    endif ()
    # Coverage instrumentation of everything, Core included; libFuzzer's
    # main is linked into the fuzz_* executables only.
    list(APPEND _imu_fuzz_flags -fsanitize=fuzzer-no-link)
  endif ()
  add_compile_options(${_imu_fuzz_flags})
  set(IMU_SHARED_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../../../shared/data" CACHE PATH
    "Folder of the shared reference recordings (seeds only; never committed)")
  # Core without its tests (they belong to the main build); only what the
  # targets link is built.
  set(BUILD_TESTING OFF)
  add_subdirectory("${CMAKE_CURRENT_SOURCE_DIR}/../../Core" core EXCLUDE_FROM_ALL)
  enable_testing()
  set(_imu_fuzz_standalone TRUE)
else ()
  set(_imu_fuzz_standalone FALSE)
  set(IMU_FUZZ_LIBFUZZER OFF)
  if (NOT TARGET imu_core)
    message(STATUS "Testing/Fuzz: no imu_core target, replay drivers skipped")
    return ()
  endif ()
endif ()

get_filename_component(_imu_source_root "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
set(imu_fuzz_targets bids bids_sidecar json_text calibration subject mapping xbus xbuscap trigno c3d
  sensorfiles)

add_library(imu_fuzz_support STATIC
  FuzzSupport.cpp JsonMutator.cpp TextMutators.cpp XBusMutator.cpp BidsHarness.cpp)
target_include_directories(imu_fuzz_support PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(imu_fuzz_support PUBLIC imu_core)
target_compile_options(imu_fuzz_support PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)

# The seed corpus, built at run time from Data/, Testing/Data/ and the shared data.
add_executable(imu_fuzz_seeds make_seeds.cpp)
target_link_libraries(imu_fuzz_seeds PRIVATE imu_fuzz_support)
target_compile_options(imu_fuzz_seeds PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)

foreach (_t IN LISTS imu_fuzz_targets)
  add_executable(imu_fuzz_replay_${_t} fuzz_${_t}.cpp ReplayMain.cpp)
  target_link_libraries(imu_fuzz_replay_${_t} PRIVATE imu_fuzz_support)
  target_compile_options(imu_fuzz_replay_${_t} PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
  if (IMU_FUZZ_LIBFUZZER)
    add_executable(fuzz_${_t} fuzz_${_t}.cpp)
    target_compile_definitions(fuzz_${_t} PRIVATE IMU_FUZZ_LIBFUZZER)
    target_link_options(fuzz_${_t} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(fuzz_${_t} PRIVATE imu_fuzz_support)
    target_compile_options(fuzz_${_t} PRIVATE -Wall -Wextra)
  endif ()
endforeach ()

# Tests. The seed corpus first (a fixture), then per target: the replay of
# the committed seeds, the regressions, the generated seeds and 300
# mutations of each committed input through the replay driver.
set(_imu_fuzz_seed_dir "${CMAKE_CURRENT_BINARY_DIR}/seeds")
set(_imu_shared "${IMU_SHARED_DATA_DIR}")
add_test(NAME fuzz.seeds
  COMMAND imu_fuzz_seeds all "${_imu_fuzz_seed_dir}" "${_imu_source_root}" "${_imu_shared}")
set_tests_properties(fuzz.seeds PROPERTIES FIXTURES_SETUP imu_fuzz_seeds LABELS fuzz TIMEOUT 120)
foreach (_t IN LISTS imu_fuzz_targets)
  # Committed inputs: small seeds made by hand for this project, and the
  # minimized reproducers of every bug found (regressions/<target>/).
  set(_inputs)
  foreach (_d IN ITEMS seeds regressions)
    if (EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${_d}/${_t}")
      list(APPEND _inputs "${CMAKE_CURRENT_SOURCE_DIR}/${_d}/${_t}")
    endif ()
  endforeach ()
  add_test(NAME fuzz.replay.${_t}
    COMMAND imu_fuzz_replay_${_t} ${_inputs} "${_imu_fuzz_seed_dir}/${_t}")
  set_tests_properties(fuzz.replay.${_t} PROPERTIES FIXTURES_REQUIRED imu_fuzz_seeds LABELS fuzz TIMEOUT 300)
  if (_inputs)
    add_test(NAME fuzz.mutate.${_t}
      COMMAND imu_fuzz_replay_${_t} --mutate 300 ${_inputs})
    set_tests_properties(fuzz.mutate.${_t} PROPERTIES LABELS fuzz TIMEOUT 300)
  endif ()
endforeach ()

# The short libFuzzer runs (Scripts/fuzz.sh short): in the fuzz build itself,
# and from the main build when a fuzz build exists (it builds nothing).
set(IMU_FUZZ_SHORT_SECONDS 20 CACHE STRING "Seconds of each target's short fuzz run in the tests")
if (_imu_fuzz_standalone)
  set(_imu_fuzz_build "${CMAKE_BINARY_DIR}")
else ()
  set(IMU_FUZZ_BUILD_DIR "${PROJECT_SOURCE_DIR}/build-fuzz" CACHE PATH
    "The clang fuzz build (Scripts/fuzz.sh build) whose targets the short fuzz runs use")
  set(_imu_fuzz_build "${IMU_FUZZ_BUILD_DIR}")
endif ()
# Without a fuzz build these tests fail and say how to make one.
foreach (_t IN LISTS imu_fuzz_targets)
  add_test(NAME fuzz.short.${_t}
    COMMAND "${_imu_source_root}/Scripts/fuzz.sh" short ${_t})
  set_tests_properties(fuzz.short.${_t} PROPERTIES
    ENVIRONMENT "IMU_FUZZ_BUILD_DIR=${_imu_fuzz_build};IMU_FUZZ_SHORT_SECONDS=${IMU_FUZZ_SHORT_SECONDS};IMU_SHARED_DATA_DIR=${_imu_shared}"
    LABELS "fuzz;fuzz_short" TIMEOUT 600)
endforeach ()
