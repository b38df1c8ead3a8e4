# Eigen's heavy decompositions, instantiated once (common/eigen_decompositions.h).
add_library(bid_eigen_decompositions STATIC
  common/eigen_decompositions_real_eigensolver.cc
  common/eigen_decompositions_other_eigensolvers.cc
  common/eigen_decompositions_svd.cc
  common/eigen_decompositions_lu_cholesky_qr.cc
)
target_include_directories(bid_eigen_decompositions PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(bid_eigen_decompositions PUBLIC Eigen3::Eigen)
target_compile_features(bid_eigen_decompositions PUBLIC cxx_std_20)

# Helpers shared by every core module (input checks, angles, the shared
# decompositions).
add_library(bid_common INTERFACE)
target_include_directories(bid_common INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(bid_common INTERFACE Eigen3::Eigen bid_eigen_decompositions)

# Each module (identification, control, delay, recovery, strategy, ...) is a
# subfolder with its own CMakeLists.txt defining library bid_<module>.
# Targets are linked by name, so the order folders are added in does not
# matter.
bid_add_module_dirs(.)
