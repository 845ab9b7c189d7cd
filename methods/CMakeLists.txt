# The method registry (method_registry.hpp): its types, the bench cases its timed units run on, and the entries of
# this library's methods and of the references. Each peer's entries are in peer/, and the registry of a build
# (with the peers compiled in) is cmtm_peers' methodRegistry() (peer/registration.hpp).
add_library(cmtm_methods STATIC
  method_registry.cpp
  agreement.cpp
  bench_case.cpp
  cmtm_methods.cpp
  reference_methods.cpp
)
target_include_directories(cmtm_methods PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/peer)
target_link_libraries(cmtm_methods PUBLIC cmtm PRIVATE cmtm_warnings)
