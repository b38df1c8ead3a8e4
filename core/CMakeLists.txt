# Eigen's heavy decompositions, instantiated once (common/eigen_decompositions.h).
add_library(bid_eigen_decompositions STATIC
  common/eigen_decompositions_real_eigensolver.cc
  common/eigen_decompositions_symmetric_and_svd.cc
  common/eigen_decompositions_lu_cholesky_qr.cc
)
target_include_directories(bid_eigen_decompositions PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(bid_eigen_decompositions PUBLIC Eigen3::Eigen)
target_compile_features(bid_eigen_decompositions PUBLIC cxx_std_20)

# Which instruction-set clone of the SIMD kernels runs (common/simd_isa.h).
add_library(bid_simd_isa STATIC common/simd_isa.cc)
target_include_directories(bid_simd_isa PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_features(bid_simd_isa PUBLIC cxx_std_20)

# Helpers shared by every core module (input checks, angles, the shared
# decompositions, the SIMD clone choice).
add_library(bid_common INTERFACE)
target_include_directories(bid_common INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(bid_common INTERFACE Eigen3::Eigen bid_eigen_decompositions
  bid_simd_isa)

# Each module (identification, control, delay, recovery, strategy, ...) is a
# subfolder with its own CMakeLists.txt defining library bid_<module>.
# Targets are linked by name, so the order folders are added in does not
# matter.
bid_add_module_dirs(.)

# Every core file parses Eigen, about 3 s of CPU each at -O3. The modules
# share their flags, so Eigen (with the shared decompositions' declarations)
# is parsed once into a precompiled header that every core library reuses.
if(BALANCE_ID_PRECOMPILED_HEADERS)
  file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/bid_core_pch.cc
       CONTENT "// precompiled headers only\n")
  add_library(bid_core_pch OBJECT ${CMAKE_CURRENT_BINARY_DIR}/bid_core_pch.cc)
  target_link_libraries(bid_core_pch PRIVATE bid_common)
  target_precompile_headers(bid_core_pch PRIVATE
    <algorithm> <cmath> <complex> <limits> <sstream> <string> <vector>
    <Eigen/Dense> ${PROJECT_SOURCE_DIR}/core/common/eigen_decompositions.h)
  get_property(module_dirs DIRECTORY PROPERTY SUBDIRECTORIES)
  foreach(dir ${module_dirs})
    get_property(module_targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
    foreach(target ${module_targets})
      get_target_property(type ${target} TYPE)
      if(type STREQUAL "STATIC_LIBRARY")
        target_precompile_headers(${target} REUSE_FROM bid_core_pch)
        target_compile_options(${target} PRIVATE -Winvalid-pch)
      endif()
    endforeach()
  endforeach()
endif()
