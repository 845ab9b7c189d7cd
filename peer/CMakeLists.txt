if(CMTM_HAVE_PINOCCHIO)
  # The Pinocchio adapter: one translation unit that includes Pinocchio, linked against the precompiled
  # libpinocchio_default (header-only builds take ~3x longer), and its registry entries. Never with -march=native:
  # it breaks the wheel's ABI.
  add_library(cmtm_pinocchio STATIC pinocchio_peer.cpp pinocchio_methods.cpp)
  target_include_directories(cmtm_pinocchio PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_include_directories(cmtm_pinocchio SYSTEM PRIVATE ${CMTM_PINOCCHIO_DIR}/include)
  target_compile_definitions(cmtm_pinocchio PRIVATE BOOST_MPL_LIMIT_LIST_SIZE=30 BOOST_MPL_LIMIT_VECTOR_SIZE=30
                             BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS BOOST_FUSION_INVOKE_MAX_ARITY=12
                             PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION
                             INTERFACE CMTM_HAVE_PINOCCHIO=1
                             CMTM_EXAMPLE_ROBOT_DATA="${CMTM_PINOCCHIO_DIR}/share/example-robot-data/robots")
  target_compile_options(cmtm_pinocchio PRIVATE -Wall -Wextra)
  target_link_libraries(cmtm_pinocchio PUBLIC cmtm cmtm_methods ${CMTM_PINOCCHIO_DIR}/lib/libpinocchio_default.so)
  # Consumers run from the build tree with the venv's libraries.
  set(CMAKE_BUILD_RPATH "${CMAKE_BUILD_RPATH};${CMTM_PINOCCHIO_DIR}/lib" PARENT_SCOPE)
endif()

# The MuJoCo adapter against the wheel's libmujoco (a C library: no ABI concerns): the model builder and conventions
# (mujoco_model), the derivative peer, the simulator, and its registry entries.
if(CMTM_HAVE_MUJOCO)
  add_library(cmtm_mujoco STATIC mujoco_model.cpp mujoco_peer.cpp mujoco_simulator.cpp mujoco_methods.cpp)
  target_include_directories(cmtm_mujoco PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_include_directories(cmtm_mujoco SYSTEM PRIVATE ${CMTM_MUJOCO_DIR}/include)
  target_compile_definitions(cmtm_mujoco INTERFACE CMTM_HAVE_MUJOCO=1)
  target_compile_options(cmtm_mujoco PRIVATE -Wall -Wextra)
  target_link_libraries(cmtm_mujoco PUBLIC cmtm cmtm_methods ${CMTM_MUJOCO_LIBRARY})
  set(CMAKE_BUILD_RPATH "${CMAKE_BUILD_RPATH};${CMTM_MUJOCO_DIR}" PARENT_SCOPE)
endif()

# The registration point: the method registry of this build (registration.hpp), every built peer's entries in it.
# Built with or without peers; the commands link this and nothing peer-specific.
add_library(cmtm_peers STATIC registration.cpp)
target_link_libraries(cmtm_peers PUBLIC cmtm_methods PRIVATE cmtm_warnings)
foreach(_cmtm_peer cmtm_pinocchio cmtm_mujoco)
  if(TARGET ${_cmtm_peer})
    target_link_libraries(cmtm_peers PUBLIC ${_cmtm_peer})
  endif()
endforeach()
