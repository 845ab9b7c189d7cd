# cmtm-bench: commands/ (one file per subcommand: options, runX, registration), options/ (model and state
# selection), reports/ (the scaling study, its timing and fits, validation, the robots table, the methods table),
# output/ (files, JSON, build facts). The methods come from the registry (cmtm_peers: methods/ and peer/).
add_executable(cmtm-bench
  main.cpp
  commands/info_command.cpp
  commands/eval_command.cpp
  commands/validate_command.cpp
  commands/grad_command.cpp
  commands/scale_command.cpp
  commands/report_command.cpp
  commands/check_command.cpp
  commands/robots_command.cpp
  commands/optimize_command.cpp
  commands/simulate_command.cpp
  commands/identify_command.cpp
  commands/methods_command.cpp
  commands/codegen_command.cpp
  options/model_options.cpp
  options/state_options.cpp
  reports/scaling.cpp
  reports/benchmark_timing.cpp
  reports/slope_fit.cpp
  reports/methods_table.cpp
  reports/validation.cpp
  reports/robots.cpp
  output/output_file.cpp
  output/build_info.cpp
)
target_include_directories(cmtm-bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cmtm-bench PRIVATE cmtm cmtm_peers cmtm_warnings CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json
                      benchmark::benchmark)
install(TARGETS cmtm-bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
target_include_directories(cmtm-bench PRIVATE $<TARGET_PROPERTY:Ceres::ceres,INTERFACE_INCLUDE_DIRECTORIES>)
set_source_files_properties(output/build_info.cpp PROPERTIES COMPILE_DEFINITIONS "CMTM_BENCHMARK_VERSION=\"${benchmark_VERSION}\"")
