# app: the `saae` command line (cli/, always) and `saae-studio` (studio/, with
# SAAE_BUILD_STUDIO). Neither includes the other.
# The commands live in a library so that tests can call them in-process.
file(GLOB_RECURSE SAAE_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
list(FILTER SAAE_CLI_SOURCES EXCLUDE REGEX "/saae_main\\.cpp$")
# Commands that draw need the renderer; without it commands.cpp says so.
if(NOT SAAE_BUILD_STUDIO)
  list(FILTER SAAE_CLI_SOURCES EXCLUDE REGEX "/cmd_render\\.cpp$|/cmd_bench_character\\.cpp$")
endif()
add_library(saae_cli STATIC ${SAAE_CLI_SOURCES})
target_link_libraries(saae_cli PUBLIC saae_core CLI11::CLI11)
if(SAAE_BUILD_STUDIO)
  target_link_libraries(saae_cli PUBLIC saae_render)
  target_compile_definitions(saae_cli PUBLIC SAAE_HAVE_RENDER=1)
endif()
# `saae bench train --peer` finds the PyTorch peer in the shared folder.
target_compile_definitions(saae_cli PRIVATE SAAE_SHARED_DIR="${SAAE_SHARED_DIR}")
# `saae bench io --peer` runs three.js's BVHLoader from tools/node.
set_source_files_properties(cli/bench/cmd_bench_io.cpp PROPERTIES
  COMPILE_DEFINITIONS SAAE_NODE_TOOLS_DIR="${PROJECT_SOURCE_DIR}/tools/node")
saae_warnings(saae_cli)
saae_optimise(saae_cli)

add_executable(saae cli/saae_main.cpp)
target_link_libraries(saae PRIVATE saae_cli)
saae_warnings(saae)

# saae-studio: the desktop studio. Its App lives in a library so that the
# test_ui binary can drive it headless.
if(SAAE_BUILD_STUDIO)
  find_package(glfw3 3.3 REQUIRED)
  file(GLOB_RECURSE SAAE_STUDIO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/studio/*.cpp)
  list(FILTER SAAE_STUDIO_SOURCES EXCLUDE REGEX "/studio_main\\.cpp$")
  add_library(saae_studio_app STATIC ${SAAE_STUDIO_SOURCES})
  target_link_libraries(saae_studio_app PUBLIC saae_ui saae_core nlohmann_json::nlohmann_json
                                        PRIVATE glfw ${CMAKE_DL_LIBS})
  saae_warnings(saae_studio_app)
  saae_optimise(saae_studio_app)

  add_executable(saae-studio studio/studio_main.cpp)
  target_link_libraries(saae-studio PRIVATE saae_studio_app CLI11::CLI11)
  saae_warnings(saae-studio)
endif()
