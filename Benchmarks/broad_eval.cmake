# broad_eval: Core-only evaluation of the fusion methods on BROAD trials
# converted to Motion-BIDS (see Benchmarks/broad_eval.cpp). Include this file
# from Benchmarks/CMakeLists.txt: include("${CMAKE_CURRENT_LIST_DIR}/broad_eval.cmake")
add_executable(broad_eval "${CMAKE_CURRENT_LIST_DIR}/broad_eval.cpp")
target_link_libraries(broad_eval PRIVATE imu_core)
target_compile_options(broad_eval PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
