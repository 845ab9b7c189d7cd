# libFuzzer harnesses, one per reader (fuzz/README.md). Built with CMTM_FUZZ=ON under clang; scripts/sanitize.sh
# builds them with ASan + UBSan, replays fixtures/fuzz/ and the seed corpora, and fuzzes each briefly.
set(CMTM_FUZZ_HARNESSES fuzz_urdf fuzz_model_json fuzz_state fuzz_cost fuzz_scenario fuzz_generator)
foreach(harness IN LISTS CMTM_FUZZ_HARNESSES)
  add_executable(${harness} ${harness}.cpp)
  target_link_libraries(${harness} PRIVATE cmtm cmtm_warnings)
  target_include_directories(${harness} PRIVATE ${CMAKE_SOURCE_DIR}/lib/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${harness} PRIVATE CMTM_FIXTURES_DIR="${CMAKE_SOURCE_DIR}/fixtures")
  target_link_options(${harness} PRIVATE -fsanitize=fuzzer)
endforeach()
