# An external project that finds the installed package: cmtm::cmtm_core alone (Eigen only) and cmtm::cmtm.
cmake_minimum_required(VERSION 3.25)
project(cmtm_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(cmtm REQUIRED)
add_executable(core_only core_only.cpp)
target_link_libraries(core_only PRIVATE cmtm::cmtm_core)
add_executable(everything everything.cpp)
target_link_libraries(everything PRIVATE cmtm::cmtm)
