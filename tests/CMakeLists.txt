# Tests: one Catch2 binary per layer. test_core links saae_core alone, which
# proves that core needs no GL, GLFW or ImGui. Each TEST_CASE becomes a CTest
# test (catch_discover_tests), so `ctest -R parity` runs the parity test.
include(Catch)
add_library(saae_test_main STATIC test_main.cpp)
target_link_libraries(saae_test_main PUBLIC Catch2::Catch2)
target_compile_definitions(saae_test_main PUBLIC
  SAAE_SHARED_DIR="${SAAE_SHARED_DIR}"
  SAAE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SAAE_BINARY_DIR="${PROJECT_BINARY_DIR}")

# saae_test_sources(name dir SOURCES... LIBS...): a test binary of the given
# sources, its tests named "dir:<TEST_CASE>".
function(saae_test_sources name dir)
  cmake_parse_arguments(_t "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${_t_SOURCES})
  target_link_libraries(${name} PRIVATE saae_test_main ${_t_LIBS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  saae_warnings(${name})
  saae_optimise(${name})
  # `--warn NoTests` fails a CTest test whose name selects no TEST_CASE. A
  # name with a ';' is split in two by catch_discover_tests, and each half
  # used to "pass" by running nothing; now it fails, so keep ';' out of names.
  catch_discover_tests(${name} TEST_PREFIX "${dir}:" DISCOVERY_TIMEOUT 60
                       EXTRA_ARGS --warn NoTests
                       WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
endfunction()

# saae_test_binary(name dir LIBS...): every .cpp under tests/dir.
function(saae_test_binary name dir)
  file(GLOB_RECURSE _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  saae_test_sources(${name} ${dir} SOURCES ${_srcs} LIBS ${ARGN})
endfunction()

saae_test_binary(test_core core saae_core)
# The TSan run (scripts/sanitizer-tests thread) runs only the tests that start
# threads, all in these files: a binary of them alone spares that build the
# rest of test_core, about two minutes of the CI budget.
if(SAAE_SANITIZE STREQUAL "thread")
  saae_test_sources(test_core_threads core LIBS saae_core SOURCES
                    core/model/test_trainer.cpp core/model/test_training.cpp core/model/test_disk_full.cpp)
endif()
saae_test_binary(test_app app saae_cli)
# The signal test runs the built `saae` as a child process.
add_dependencies(test_app saae)
if(SAAE_BUILD_STUDIO)
  saae_test_binary(test_render render saae_render)
  saae_test_binary(test_ui ui saae_ui saae_studio_app)
endif()

# The layout rules of CONTRIBUTING.md (layers, core's folders in their order,
# no GL in core, at most 15 sources a folder), on the real tree; and on a
# small tree that breaks them, which the check must reject.
add_test(NAME layout:includes
         COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/SaaeCheckLayout.cmake)
add_test(NAME layout:rejects-upward-include
         COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/layout/broken
                 -P ${PROJECT_SOURCE_DIR}/cmake/SaaeCheckLayout.cmake)
set_tests_properties(layout:rejects-upward-include PROPERTIES
                     PASS_REGULAR_EXPRESSION "core/motion includes \"core/eval/score.h\" of core/eval")

# The PyTorch trainer (pytorch/train.py) against the Eigen one, and its model
# files in `saae`: tests/torch/test_torch_trainer.py, which skips (CTest
# "Skipped", saying why) where no Python interpreter imports torch
# (scripts/install-deps --peer installs Debian's python3-torch, which only
# Debian's own /usr/bin/python3 sees, not a pyenv python3 earlier on PATH).
# saae_torch_replay records K Eigen training steps for train.py --replay.
add_executable(saae_torch_replay torch/write_replay.cpp)
target_link_libraries(saae_torch_replay PRIVATE saae_core)
set_target_properties(saae_torch_replay PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
saae_warnings(saae_torch_replay)
saae_optimise(saae_torch_replay)
set(SAAE_TORCH_PYTHON "" CACHE FILEPATH "Python that imports torch, for the torch: tests (empty: found)")
set(_saae_torch_python "${SAAE_TORCH_PYTHON}")
if(NOT _saae_torch_python)
  find_program(_saae_path_python NAMES python3)
  foreach(_candidate ${_saae_path_python} /usr/bin/python3)
    if(EXISTS "${_candidate}" AND NOT _saae_torch_python)
      execute_process(COMMAND "${_candidate}" -c "import torch" RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_QUIET)
      if(_rc EQUAL 0)
        set(_saae_torch_python "${_candidate}")
      endif()
    endif()
  endforeach()
  if(NOT _saae_torch_python)
    set(_saae_torch_python "${_saae_path_python}")  # runs the tests so that they say why they skip
  endif()
endif()
if(_saae_torch_python)
  foreach(_t parity init ddp)
    add_test(NAME torch:${_t}
             COMMAND "${_saae_torch_python}" ${CMAKE_CURRENT_SOURCE_DIR}/torch/test_torch_trainer.py ${_t}
                     --saae $<TARGET_FILE:saae> --replay-writer $<TARGET_FILE:saae_torch_replay>
                     --work ${PROJECT_BINARY_DIR}/test-scratch/torch-${_t})
    set_tests_properties(torch:${_t} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600
                         ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;OMP_NUM_THREADS=1")
  endforeach()
  message(STATUS "torch: tests run with ${_saae_torch_python}")
else()
  message(STATUS "torch: no python3, the torch: tests are not added")
endif()
