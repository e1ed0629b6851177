# ui: the studio's Dear ImGui panels (free functions from a StudioView to
# Commands), the loss plot, the latent map and a software rasteriser for
# headless screenshots. Depends on render and core; never on GLFW.
find_package(PkgConfig REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
file(GLOB_RECURSE SAAE_UI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(saae_ui STATIC ${SAAE_UI_SOURCES})
target_link_libraries(saae_ui PUBLIC saae_render saae_core PkgConfig::IMGUI)
saae_warnings(saae_ui)
saae_optimise(saae_ui)
