# The cmtm library, in four targets by dependency (docs/architecture.md):
#   cmtm_core       core, spatial, multibody, dynamics, derivatives, gradient, batch,  Eigen only
#                   identification
#   cmtm_io         URDF, JSON models and states, model names                     + urdfdom (private), nlohmann-json
#   cmtm_reference  finite differences and ceres::Jet autodiff of the reference   + Ceres (Jet)
#   cmtm_motion     trajectories, geometry, scenarios, the L-BFGS driver           + Ceres (solver), cmtm_io
# and cmtm (alias cmtm::cmtm), which links all four. Each heavy template instantiation (double, ceres::Jet)
# lives in its own .cpp so that -j2 helps. Private headers stay in src/ and are not installed.
function(cmtm_library name)
  add_library(${name} ${ARGN})
  add_library(cmtm::${name} ALIAS ${name})
  target_include_directories(${name}
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>)
  target_link_libraries(${name} PRIVATE $<BUILD_INTERFACE:cmtm_warnings>)
endfunction()

cmtm_library(cmtm_core
  src/core/error.cpp
  src/core/parse.cpp
  src/core/random.cpp
  src/core/thread_pool.cpp
  src/core/version.cpp
  src/spatial/so3.cpp
  src/spatial/cmtm_algebra.cpp
  src/multibody/model.cpp
  src/multibody/state.cpp
  src/multibody/tangent_state.cpp
  src/multibody/generators.cpp
  src/multibody/joint_jet.cpp
  src/multibody/configuration.cpp
  src/dynamics/reference_dynamics_double.cpp
  src/dynamics/inverse_dynamics.cpp
  src/dynamics/forward_dynamics.cpp
  src/dynamics/simulation_step.cpp
  src/derivatives/cmtm_derivatives.cpp
  src/derivatives/quantity.cpp
  src/derivatives/forward_dynamics_derivatives.cpp
  src/derivatives/step_derivatives.cpp
  src/derivatives/suleiman.cpp
  src/gradient/cost.cpp
  src/gradient/dgc.cpp
  src/gradient/jacobian_route.cpp
  src/gradient/gradient_data.cpp
  src/gradient/hessian.cpp
  src/batch/batch_derivatives.cpp
  src/codegen/expression_graph.cpp
  src/codegen/cmtm_codegen.cpp
  src/identification/regressor.cpp
  src/identification/base_parameters.cpp
  src/identification/excitation.cpp
  src/identification/least_squares.cpp
)
add_dependencies(cmtm_core cmtm_git_revision)
# Only version.cpp reads the generated revision header: the other sources keep one command line in every build tree,
# so that ccache (scripts/build.sh, setup.sh's pip build) serves the second tree's compile from the first's.
set_source_files_properties(src/core/version.cpp PROPERTIES INCLUDE_DIRECTORIES ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(cmtm_core PUBLIC Eigen3::Eigen Threads::Threads)

cmtm_library(cmtm_io
  src/io/input_file.cpp
  src/io/json_read.cpp
  src/io/json_model.cpp
  src/io/state_json.cpp
  src/io/urdf_loader.cpp
  src/io/model_source.cpp
)
target_link_libraries(cmtm_io PUBLIC cmtm_core nlohmann_json::nlohmann_json
                              PRIVATE urdfdom::urdfdom_model console_bridge::console_bridge)

cmtm_library(cmtm_reference
  src/reference/finite_difference.cpp
  src/reference/autodiff.cpp
  src/reference/autodiff_second_order.cpp
  src/reference/method.cpp
)
# Only ceres/jet.h (header-only) is used here: the include path, not the solver library.
target_include_directories(cmtm_reference PRIVATE $<TARGET_PROPERTY:Ceres::ceres,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(cmtm_reference PUBLIC cmtm_core)

cmtm_library(cmtm_motion
  src/motion/trajectory.cpp
  src/motion/geometry.cpp
  src/motion/scenario.cpp
  src/motion/motion_problem.cpp
  src/motion/motion_optimizer.cpp
  src/motion/inverse_kinematics.cpp
  src/motion/identification_scenario.cpp
  src/motion/identification_problem.cpp
  src/motion/identification_optimizer.cpp
)
target_link_libraries(cmtm_motion PUBLIC cmtm_core cmtm_io PRIVATE Ceres::ceres)

add_library(cmtm INTERFACE)
add_library(cmtm::cmtm ALIAS cmtm)
target_link_libraries(cmtm INTERFACE cmtm_core cmtm_io cmtm_reference cmtm_motion)

string(TOUPPER "${CMAKE_BUILD_TYPE}" _cmtm_bt)
set(_cmtm_flags "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_cmtm_bt}}")
if(CMTM_NATIVE)
  string(APPEND _cmtm_flags " -march=native")
endif()
string(STRIP "${_cmtm_flags}" _cmtm_flags)
set_source_files_properties(src/core/version.cpp PROPERTIES COMPILE_DEFINITIONS
  "CMTM_VERSION=\"${PROJECT_VERSION}\";CMTM_COMPILER=\"${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} ${_cmtm_flags}\";CMTM_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\"")

install(TARGETS cmtm cmtm_core cmtm_io cmtm_reference cmtm_motion EXPORT cmtmTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/cmtm DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
