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
option(CMTM_BUILD_INSTALL_TEST "Test find_package(cmtm) from an installed prefix (off for sanitizer builds)" ON)
option(CMTM_FUZZ "Build the libFuzzer harnesses in fuzz/ (clang only; instruments every target for coverage)" OFF)
# Sanitizers for every target, e.g. "address,undefined,float-cast-overflow" (scripts/sanitize.sh); empty: none.
set(CMTM_SANITIZE "" CACHE STRING "Comma-separated -fsanitize= list applied to every target")
if(CMTM_SANITIZE)
  add_compile_options(-fsanitize=${CMTM_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${CMTM_SANITIZE})
  add_compile_definitions(CMTM_SANITIZED=1)
endif()
if(CMTM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "CMTM_FUZZ=ON needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

include(GNUInstallDirs)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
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

# Pinocchio as a peer library (scripts/setup.sh --peers puts it in .venv). AUTO: use it when found.
set(CMTM_WITH_PINOCCHIO AUTO CACHE STRING "Build the Pinocchio peer adapter: AUTO, ON or OFF")
set_property(CACHE CMTM_WITH_PINOCCHIO PROPERTY STRINGS AUTO ON OFF)
set(CMTM_PINOCCHIO_PREFIX "" CACHE PATH "cmeel prefix holding Pinocchio (default: .venv/lib/python3*/site-packages/cmeel.prefix)")
set(CMTM_HAVE_PINOCCHIO OFF)
if(NOT CMTM_WITH_PINOCCHIO STREQUAL "OFF")
  if(NOT CMTM_PINOCCHIO_PREFIX)
    file(GLOB _cmtm_prefixes "${CMAKE_SOURCE_DIR}/.venv/lib/python3*/site-packages/cmeel.prefix")
    list(SORT _cmtm_prefixes)
    list(GET _cmtm_prefixes -1 _cmtm_prefix)
  else()
    set(_cmtm_prefix "${CMTM_PINOCCHIO_PREFIX}")
  endif()
  if(_cmtm_prefix AND EXISTS "${_cmtm_prefix}/lib/libpinocchio_default.so" AND EXISTS "${_cmtm_prefix}/include/pinocchio/multibody.hpp")
    set(CMTM_HAVE_PINOCCHIO ON)
    set(CMTM_PINOCCHIO_DIR "${_cmtm_prefix}")
    message(STATUS "Pinocchio peer: ${CMTM_PINOCCHIO_DIR}")
  elseif(CMTM_WITH_PINOCCHIO STREQUAL "ON")
    message(FATAL_ERROR "CMTM_WITH_PINOCCHIO=ON but Pinocchio was not found (run scripts/setup.sh --peers)")
  else()
    message(STATUS "Pinocchio peer: not found (scripts/setup.sh --peers installs it); building without it")
  endif()
endif()

add_subdirectory(lib)
if(CMTM_HAVE_PINOCCHIO)
  add_subdirectory(peer)
endif()
add_subdirectory(cli)
if(CMTM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CMTM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(CMTM_FUZZ)
  add_subdirectory(fuzz)
endif()

# Package config so that other projects can find_package(cmtm) and link cmtm::cmtm.
include(CMakePackageConfigHelpers)
install(EXPORT cmtmTargets NAMESPACE cmtm:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cmtm)
configure_package_config_file(cmake/cmtmConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/cmtmConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cmtm)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/cmtmConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/cmtmConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/cmtmConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cmtm)
