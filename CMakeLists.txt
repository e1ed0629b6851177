# SAAE Studio: top-level build.
# Layering (who may include whom): core <- render <- ui <- app. `core` links
# Eigen, std and tinygltf only; `test_core` links core alone, which proves it.
cmake_minimum_required(VERSION 3.20)
project(saae_studio VERSION 0.1.0 LANGUAGES C CXX)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_BINARY_DIR)
  message(FATAL_ERROR "In-source builds are not allowed: use `cmake -B build`.")
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# Executables land directly in build/ (build/saae, build/saae-studio).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

set(SAAE_SANITIZE "" CACHE STRING "Sanitizer build: address, undefined, address+undefined or thread")
option(SAAE_NATIVE "Compile for this machine's CPU (-march=native)" ON)
option(SAAE_BUILD_STUDIO "Build the GLFW + ImGui studio and the renderer" ON)
option(SAAE_FUZZ "Build libFuzzer targets (needs clang)" OFF)

# Where the shared development data lives (read in place, never copied).
set(SAAE_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH "Shared design/peers/data folder")

include(cmake/SaaeWarnings.cmake)
include(cmake/SaaeSanitize.cmake)
# Fuzzing instruments every target for libFuzzer (the targets themselves add
# libFuzzer's main) and always runs under ASan and UBSan.
if(SAAE_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Catch2 2 REQUIRED)

enable_testing()
add_subdirectory(core)
if(SAAE_BUILD_STUDIO)
  add_subdirectory(render)
  add_subdirectory(ui)
endif()
add_subdirectory(app)
add_subdirectory(tests)
if(SAAE_FUZZ)
  add_subdirectory(fuzz)
endif()
