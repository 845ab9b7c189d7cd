if(CMTM_HAVE_PINOCCHIO)
  # The Pinocchio adapter: one translation unit that includes Pinocchio, linked against the precompiled
  # libpinocchio_default (header-only builds take ~3x longer), and its registry entries. Never with -march=native:
  # it breaks the wheel's ABI.
  add_library(cmtm_pinocchio STATIC pinocchio_model.cpp pinocchio_peer.cpp pinocchio_methods.cpp)
  target_include_directories(cmtm_pinocchio PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_include_directories(cmtm_pinocchio SYSTEM PRIVATE ${CMTM_PINOCCHIO_DIR}/include)
  target_compile_definitions(cmtm_pinocchio PRIVATE BOOST_MPL_LIMIT_LIST_SIZE=30 BOOST_MPL_LIMIT_VECTOR_SIZE=30
                             BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS BOOST_FUSION_INVOKE_MAX_ARITY=12
                             PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION
                             INTERFACE CMTM_HAVE_PINOCCHIO=1
                             CMTM_EXAMPLE_ROBOT_DATA="${CMTM_PINOCCHIO_DIR}/share/example-robot-data/robots")
  target_compile_options(cmtm_pinocchio PRIVATE -Wall -Wextra)
  target_link_libraries(cmtm_pinocchio PUBLIC cmtm cmtm_methods ${CMTM_PINOCCHIO_DIR}/lib/libpinocchio_default.so)
  list(APPEND _cmtm_peer_rpath "${CMTM_PINOCCHIO_DIR}/lib")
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
  list(APPEND _cmtm_peer_rpath "${CMTM_MUJOCO_DIR}")
endif()

# Generated code compiled at run time (compiled_code.cpp): this build's C compiler and the library's optimization
# flags, a wall-clock budget, a cache under the build tree. Used by the CMTM code generator's session
# (generated_cmtm.cpp, built always: it needs no peer) and by the CasADi adapter.
enable_language(C)
add_library(cmtm_compiled_code STATIC compiled_code.cpp)
target_include_directories(cmtm_compiled_code PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(cmtm_compiled_code PRIVATE CMTM_CODEGEN_DEFAULT_CC="${CMAKE_C_COMPILER}"
                           CMTM_CODEGEN_DEFAULT_FLAGS="${CMAKE_C_FLAGS} ${CMAKE_C_FLAGS_RELEASE}"
                           CMTM_CODEGEN_DEFAULT_CACHE="${CMAKE_BINARY_DIR}/codegen-cache")
target_link_libraries(cmtm_compiled_code PUBLIC cmtm ${CMAKE_DL_LIBS} PRIVATE cmtm_warnings fmt::fmt nlohmann_json::nlohmann_json)

# CMTM specialized to the model: the generator's code (lib/src/codegen) compiled per model and loaded, behind the
# peer interface so that the bench cases open it like a peer that generates code; its registry entries cmtm-gen-*.
add_library(cmtm_generated STATIC generated_cmtm.cpp generated_cmtm_methods.cpp)
target_include_directories(cmtm_generated PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cmtm_generated PUBLIC cmtm cmtm_methods cmtm_compiled_code PRIVATE cmtm_warnings)

# The CasADi adapter: Pinocchio's RNEA on casadi::SX (pinocchio/autodiff/casadi.hpp, from the pin wheel) with CasADi's
# headers and libcasadi from the casadi wheel; its generated code is compiled at run time (cmtm_compiled_code).
if(CMTM_HAVE_CASADI)
  add_library(cmtm_casadi STATIC casadi_peer.cpp casadi_methods.cpp)
  target_include_directories(cmtm_casadi PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_include_directories(cmtm_casadi SYSTEM PRIVATE ${CMTM_PINOCCHIO_DIR}/include ${CMTM_CASADI_DIR}/include)
  target_compile_definitions(cmtm_casadi PRIVATE BOOST_MPL_LIMIT_LIST_SIZE=30 BOOST_MPL_LIMIT_VECTOR_SIZE=30
                             BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS BOOST_FUSION_INVOKE_MAX_ARITY=12
                             INTERFACE CMTM_HAVE_CASADI=1)
  target_compile_options(cmtm_casadi PRIVATE -Wall -Wextra)
  target_link_libraries(cmtm_casadi PUBLIC cmtm cmtm_methods cmtm_pinocchio cmtm_compiled_code
                        ${CMTM_CASADI_DIR}/libcasadi.so fmt::fmt)
  list(APPEND _cmtm_peer_rpath "${CMTM_CASADI_DIR}")
endif()

# The registration point: the method registry of this build (registration.hpp), every built peer's entries in it.
# Built with or without peers; the commands link this and nothing peer-specific.
add_library(cmtm_peers STATIC registration.cpp)
target_link_libraries(cmtm_peers PUBLIC cmtm_methods cmtm_generated PRIVATE cmtm_warnings)
foreach(_cmtm_peer cmtm_pinocchio cmtm_mujoco cmtm_casadi)
  if(TARGET ${_cmtm_peer})
    target_link_libraries(cmtm_peers PUBLIC ${_cmtm_peer})
  endif()
endforeach()
# Consumers run from the build tree with the venv's libraries (one assignment: PARENT_SCOPE does not update ours).
set(CMAKE_BUILD_RPATH "${CMAKE_BUILD_RPATH};${_cmtm_peer_rpath}" PARENT_SCOPE)
