# fuzz/: libFuzzer targets for every parser that reads a user's file, built
# only with -DSAAE_FUZZ=ON and clang (scripts/fuzz-smoke configures such a
# build in its own folder). The whole project is then compiled with
# -fsanitize=fuzzer-no-link plus ASan and UBSan (see the top CMakeLists), and
# each target links libFuzzer's main with -fsanitize=fuzzer.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SAAE_FUZZ=ON needs clang: configure with CC=clang CXX=clang++")
endif()

# The parsers and what they call, without the model's heavy Eigen code: the
# fuzz build then takes a fraction of a full build (the CI budget is shared).
set(_fuzz_core_sources base/atomic_file motion/bone_mesh formats/bvh data/dataset data/dataset_load
    data/demo_corpus data/features formats/gltf_export formats/gltf_import formats/gltf_reader character/character motion/kinematics
    motion/foot_contacts motion/motion motion/resample base/safetensors motion/skeleton
    formats/tinygltf_impl)
list(TRANSFORM _fuzz_core_sources PREPEND ${PROJECT_SOURCE_DIR}/core/)
list(TRANSFORM _fuzz_core_sources APPEND .cpp)
add_library(saae_fuzz_core STATIC ${_fuzz_core_sources})
target_include_directories(saae_fuzz_core PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(saae_fuzz_core SYSTEM PRIVATE ${SAAE_TINYGLTF_INCLUDE_DIR} ${SAAE_FAST_FLOAT_INCLUDE_DIR})
target_link_libraries(saae_fuzz_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json)
target_compile_definitions(saae_fuzz_core PUBLIC EIGEN_MPL2_ONLY)

foreach(target bvh labels_csv safetensors gltf character)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE saae_fuzz_core)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
  saae_warnings(fuzz_${target})
endforeach()

# Writes the seed corpora (valid files of every dialect the readers accept).
add_executable(fuzz_write_seeds write_seeds.cpp)
target_link_libraries(fuzz_write_seeds PRIVATE saae_fuzz_core)
target_include_directories(fuzz_write_seeds PRIVATE ${PROJECT_SOURCE_DIR}/tests)
set_target_properties(fuzz_write_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
saae_warnings(fuzz_write_seeds)
