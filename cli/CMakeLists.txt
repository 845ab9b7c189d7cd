add_executable(cmtm-bench
  main.cpp
  output_file.cpp
  model_options.cpp
  info_command.cpp
  eval_command.cpp
  validate_command.cpp
  grad_command.cpp
  scale_command.cpp
  scaling.cpp
  report_command.cpp
  check_command.cpp
  robots_command.cpp
  optimize_command.cpp
  state_options.cpp
  build_info.cpp
)
target_link_libraries(cmtm-bench PRIVATE cmtm cmtm_warnings CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json benchmark::benchmark)
if(TARGET cmtm_pinocchio)
  target_link_libraries(cmtm-bench PRIVATE cmtm_pinocchio)
endif()
install(TARGETS cmtm-bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
target_include_directories(cmtm-bench PRIVATE $<TARGET_PROPERTY:Ceres::ceres,INTERFACE_INCLUDE_DIRECTORIES>)
set_source_files_properties(build_info.cpp PROPERTIES COMPILE_DEFINITIONS "CMTM_BENCHMARK_VERSION=\"${benchmark_VERSION}\"")
