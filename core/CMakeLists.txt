# core: motion data, formats, datasets, the SAAE model, training, synthesis,
# evaluation and model files, one folder per concern (CONTRIBUTING.md says
# which folder may include which; tests/layout checks it). Eigen, std, nlohmann-json and tinygltf only:
# never GL, GLFW or ImGui (test_core links this library alone).
file(GLOB_RECURSE SAAE_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(saae_core STATIC ${SAAE_CORE_SOURCES})
target_include_directories(saae_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(saae_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json)
target_compile_definitions(saae_core PUBLIC EIGEN_MPL2_ONLY)
# tinygltf is Debian's header (libtinygltf-dev), compiled once in
# core/formats/tinygltf_impl.cpp without its image codecs; it uses nlohmann-json.
find_path(SAAE_TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)
target_include_directories(saae_core SYSTEM PRIVATE ${SAAE_TINYGLTF_INCLUDE_DIR})
# fast_float (libfast-float-dev, header only) parses the BVH reader's numbers.
find_path(SAAE_FAST_FLOAT_INCLUDE_DIR fast_float/fast_float.h REQUIRED)
target_include_directories(saae_core SYSTEM PRIVATE ${SAAE_FAST_FLOAT_INCLUDE_DIR})
saae_warnings(saae_core)
saae_optimise(saae_core)
