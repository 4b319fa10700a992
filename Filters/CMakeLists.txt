# IMU::Filters: thin VTK adapters over the algorithms in Core (imu_core).
# Every Filters/vtk*.h with its .cxx is a class of the module.
file(GLOB _imu_filter_headers CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/vtk*.h")
set(classes)
foreach (_h IN LISTS _imu_filter_headers)
  get_filename_component(_c "${_h}" NAME_WE)
  list(APPEND classes "${_c}")
endforeach ()
vtk_module_add_module(IMU::Filters
  CLASSES ${classes})
vtk_module_link(IMU::Filters PRIVATE imu_core)
vtk_module_compile_options(IMU::Filters PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
