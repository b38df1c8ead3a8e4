cmake_minimum_required(VERSION 3.25)
project(balance_id VERSION 0.2.0 LANGUAGES CXX)

# Release by default: the README commands and CI build optimized code.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# A rebuild on the same machine reuses unchanged objects when ccache is
# installed (scripts/install-deps.sh installs it); a first build is unchanged.
find_program(BALANCE_ID_CCACHE ccache)
if(BALANCE_ID_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  # ccache caches files that use a precompiled header only when told that
  # the header's macros and time stamps may be trusted.
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env
      CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime
      ${BALANCE_ID_CCACHE})
endif()
# Build time (docs/build.md). Outside core/, most of a cold build is
# parsing and instantiating the same gtest, protobuf, gRPC and Eigen
# templates in every translation unit, so those targets compile their
# sources as unity translation units. core/ is optimized numerics whose time
# goes to code generation, which a unity build does not share, so its files
# stay separate and compile in parallel. Test code is built with -O1 (the
# libraries it exercises keep the build type's flags).
option(BALANCE_ID_UNITY_BUILD "Compile targets outside core/ as unity translation units" ON)
set(CMAKE_UNITY_BUILD_BATCH_SIZE 16)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(BALANCE_ID_BUILD_TESTS "Build the GoogleTest suites" ON)
option(BALANCE_ID_BUILD_BENCH "Build benchmarks and the reproduction tool" ON)
option(BALANCE_ID_PRECOMPILED_HEADERS "Precompile the headers that core/ and the tests parse in every file" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

if(BALANCE_ID_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

# bid_add_gtest(<name> SOURCES <files...> LIBS <targets...>)
# One executable per suite; tests are listed at ctest time (PRE_TEST), so a
# build never runs a test binary.
function(bid_add_gtest name)
  if(NOT BALANCE_ID_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main)
  target_compile_options(${name} PRIVATE $<$<CONFIG:Release>:-O1>)
  if(TARGET bid_test_pch)
    target_precompile_headers(${name} REUSE_FROM bid_test_pch)
    # gRPC's targets add -pthread (it defines _REENTRANT, which the headers
    # test); every test target gets it so that all match the one header.
    target_compile_options(${name} PRIVATE -pthread -Winvalid-pch)
  endif()
  gtest_discover_tests(${name}
    DISCOVERY_MODE PRE_TEST
    DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS "${ARG_LABELS}")
endfunction()

# Adds every immediate subfolder of <dir> that has a CMakeLists.txt, so each
# module owns its own build file.
function(bid_add_module_dirs dir)
  file(GLOB children LIST_DIRECTORIES true "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*")
  list(SORT children)
  foreach(child ${children})
    if(IS_DIRECTORY "${child}" AND EXISTS "${child}/CMakeLists.txt")
      add_subdirectory("${child}")
    endif()
  endforeach()
endfunction()

add_subdirectory(core)
set(CMAKE_UNITY_BUILD ${BALANCE_ID_UNITY_BUILD})
foreach(part proto storage server clients)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt")
    add_subdirectory(${part})
  endif()
endforeach()
# Every test target includes the same system headers (gtest, Eigen, gRPC,
# protobuf, nlohmann-json), about 10 s of parsing per translation unit.
# They are parsed once into a precompiled header that all test targets
# reuse; that works because the test targets share their flags (the build
# type's, then -O1), and -Winvalid-pch says so if one ever does not.
if(BALANCE_ID_BUILD_TESTS AND BALANCE_ID_PRECOMPILED_HEADERS)
  find_package(gRPC CONFIG REQUIRED)
  find_package(nlohmann_json REQUIRED)
  file(CONFIGURE OUTPUT ${CMAKE_BINARY_DIR}/bid_test_pch.cc CONTENT "// precompiled headers only\n")
  add_library(bid_test_pch OBJECT ${CMAKE_BINARY_DIR}/bid_test_pch.cc)
  target_link_libraries(bid_test_pch PRIVATE GTest::gtest GTest::gmock Eigen3::Eigen
                        gRPC::grpc++ nlohmann_json::nlohmann_json)
  target_compile_options(bid_test_pch PRIVATE $<$<CONFIG:Release>:-O1> -pthread)
  target_precompile_headers(bid_test_pch PRIVATE
    <Eigen/Dense> ${PROJECT_SOURCE_DIR}/core/common/eigen_decompositions.h
    <gtest/gtest.h> <gmock/gmock.h> <grpcpp/grpcpp.h>
    <google/protobuf/util/json_util.h> <nlohmann/json.hpp>
    <cmath> <filesystem> <random> <regex> <string> <vector>)
endif()
if(BALANCE_ID_BUILD_TESTS)
  bid_add_module_dirs(tests)
endif()
if(BALANCE_ID_BUILD_BENCH)
  bid_add_module_dirs(bench)
endif()
