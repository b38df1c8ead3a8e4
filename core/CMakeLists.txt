# Header-only helpers shared by every core module (input checks).
add_library(bid_common INTERFACE)
target_include_directories(bid_common INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(bid_common INTERFACE Eigen3::Eigen)

# Each module (identification, control, delay, recovery, strategy, ...) is a
# subfolder with its own CMakeLists.txt defining library bid_<module>.
# Targets are linked by name, so the order folders are added in does not
# matter.
bid_add_module_dirs(.)
