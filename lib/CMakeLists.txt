# The cmtm library. Each heavy template instantiation (double, ceres::Jet) lives in its own .cpp so -j2 helps.
add_library(cmtm
  src/error.cpp
  src/so3.cpp
  src/model.cpp
  src/state.cpp
  src/generators.cpp
  src/urdf_loader.cpp
  src/json_read.cpp
  src/json_model.cpp
  src/model_source.cpp
  src/random.cpp
  src/parse.cpp
  src/version.cpp
  src/reference_dynamics_double.cpp
  src/cmtm_algebra.cpp
  src/joint_jet.cpp
  src/cmtm_derivatives.cpp
  src/quantity.cpp
  src/finite_difference_reference.cpp
  src/autodiff_reference.cpp
  src/suleiman.cpp
  src/cost.cpp
  src/dgc.cpp
  src/trajectory.cpp
  src/geometry.cpp
  src/scenario.cpp
  src/motion_problem.cpp
  src/motion_optimizer.cpp
  src/inverse_kinematics.cpp
)
add_library(cmtm::cmtm ALIAS cmtm)
add_dependencies(cmtm cmtm_git_revision)
target_include_directories(cmtm PRIVATE $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated>)
target_include_directories(cmtm PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(cmtm
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE $<BUILD_INTERFACE:cmtm_warnings> urdfdom::urdfdom_model console_bridge::console_bridge)
# Ceres: ceres::Jet (autodiff references) and the GradientProblemSolver (motion_optimizer.cpp).
target_link_libraries(cmtm PRIVATE Ceres::ceres)
string(TOUPPER "${CMAKE_BUILD_TYPE}" _cmtm_bt)
set(_cmtm_flags "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_cmtm_bt}}")
if(CMTM_NATIVE)
  string(APPEND _cmtm_flags " -march=native")
endif()
string(STRIP "${_cmtm_flags}" _cmtm_flags)
set_source_files_properties(src/version.cpp PROPERTIES COMPILE_DEFINITIONS
  "CMTM_VERSION=\"${PROJECT_VERSION}\";CMTM_COMPILER=\"${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} ${_cmtm_flags}\";CMTM_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\"")

install(TARGETS cmtm EXPORT cmtmTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/cmtm DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
