# The Python module cmtm._cmtm (pybind11), with CMTM_PYTHON=ON or through `pip install .` (scikit-build-core).
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
if(NOT pybind11_DIR)
  execute_process(COMMAND "${Python_EXECUTABLE}" -c "import pybind11; print(pybind11.get_cmake_dir())"
                  OUTPUT_VARIABLE pybind11_DIR OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _cmtm_pb)
endif()
find_package(pybind11 CONFIG REQUIRED)
# One translation unit per concept (bindings/expose-*.cpp), as Pinocchio's bindings are.
pybind11_add_module(_cmtm cmtm_module.cpp bindings/conversions.cpp bindings/expose-model.cpp bindings/expose-workspace.cpp
                    bindings/expose-references.cpp bindings/expose-motion.cpp bindings/expose-identification.cpp
                    bindings/expose-batch.cpp)
target_include_directories(_cmtm PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(_cmtm PRIVATE cmtm)
set_target_properties(_cmtm PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/cmtm)
set(CMTM_PYTHON_FILES cmtm/__init__.py cmtm/__init__.pyi cmtm/pinocchio.py cmtm/study.py cmtm/py.typed)
foreach(f ${CMTM_PYTHON_FILES})  # copied at configure time; an edit re-runs the configuration
  configure_file(${f} ${CMAKE_CURRENT_BINARY_DIR}/${f} COPYONLY)
endforeach()
if(SKBUILD)  # the wheel holds only the package (install.components = ["python"] in pyproject.toml)
  install(TARGETS _cmtm DESTINATION cmtm COMPONENT python)
  install(FILES ${CMTM_PYTHON_FILES} DESTINATION cmtm COMPONENT python)
endif()

# The pytest suite as a ctest (label python): the module from this build tree, cmtm-bench for the bitwise checks.
if(CMTM_BUILD_TESTS AND NOT SKBUILD)
  add_test(NAME python.pytest COMMAND ${Python_EXECUTABLE} -m pytest -q ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python.pytest PROPERTIES LABELS python
                       ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};CMTM_BENCH=$<TARGET_FILE:cmtm-bench>")
  # The package scripts/setup.sh installed into the interpreter's environment (pip install .), from outside the tree.
  add_test(NAME python.installed COMMAND ${Python_EXECUTABLE} -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_installed.py
           $<TARGET_FILE:cmtm-bench>)
  set_tests_properties(python.installed PROPERTIES LABELS python WORKING_DIRECTORY /)
endif()
