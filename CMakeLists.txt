cmake_minimum_required(VERSION 3.25)
project(cmtm VERSION 0.1.0 DESCRIPTION "Comprehensive Motion Transformation Matrix derivatives of robot dynamics" LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(CMTM_NATIVE "Compile with -march=native (changes Eigen's alignment; opt-in)" OFF)
option(CMTM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CMTM_BUILD_BENCH "Build the Google Benchmark suite" ON)

include(GNUInstallDirs)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# urdfdom's config rejects a version argument: ask without one.
find_package(urdfdom REQUIRED)
find_package(console_bridge REQUIRED)
find_package(Ceres REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
# Google Benchmark is used as a library by `cmtm-bench scale` and by the bench/ suites.
find_package(benchmark REQUIRED)

# Warnings apply to our own targets only.
add_library(cmtm_warnings INTERFACE)
target_compile_options(cmtm_warnings INTERFACE -Wall -Wextra)
if(CMTM_NATIVE)
  target_compile_options(cmtm_warnings INTERFACE -march=native)
endif()

# Git revision recorded in every report, regenerated at every build (cmake/git_revision.cmake).
add_custom_target(cmtm_git_revision ALL
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUT=${CMAKE_BINARY_DIR}/generated/cmtm_git_revision.hpp
          -P ${CMAKE_SOURCE_DIR}/cmake/git_revision.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/cmtm_git_revision.hpp
  COMMENT "git revision")

add_subdirectory(lib)
add_subdirectory(cli)
if(CMTM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CMTM_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# Package config so that other projects can find_package(cmtm) and link cmtm::cmtm.
include(CMakePackageConfigHelpers)
install(EXPORT cmtmTargets NAMESPACE cmtm:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cmtm)
configure_package_config_file(cmake/cmtmConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/cmtmConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cmtm)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/cmtmConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/cmtmConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/cmtmConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cmtm)
