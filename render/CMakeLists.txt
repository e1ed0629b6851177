# render: the OpenGL skeleton renderer and its context backends (GLFW window,
# OSMesa headless). Depends on core (+ GL, GLM, GLFW, OSMesa, stb); never on
# ImGui. The GLSL sources of shaders/ are embedded into the library at build
# time by cmake/SaaeEmbedShaders.cmake, so nothing is read at run time.
find_package(glfw3 3.3 REQUIRED)
find_package(glm REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_path(SAAE_STB_INCLUDE_DIR stb/stb_image_write.h REQUIRED)

file(GLOB SAAE_SHADER_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/shaders/*.glsl)
set(SAAE_EMBEDDED_SHADERS ${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.cpp)
add_custom_command(
  OUTPUT ${SAAE_EMBEDDED_SHADERS}
  COMMAND ${CMAKE_COMMAND} -DOUT=${SAAE_EMBEDDED_SHADERS} "-DFILES=${SAAE_SHADER_FILES}"
          -P ${PROJECT_SOURCE_DIR}/cmake/SaaeEmbedShaders.cmake
  DEPENDS ${SAAE_SHADER_FILES} ${PROJECT_SOURCE_DIR}/cmake/SaaeEmbedShaders.cmake
  COMMENT "Embedding shaders/*.glsl"
  VERBATIM)

file(GLOB_RECURSE SAAE_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(saae_render STATIC ${SAAE_RENDER_SOURCES} ${SAAE_EMBEDDED_SHADERS})
target_include_directories(saae_render PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(saae_render SYSTEM PRIVATE ${SAAE_STB_INCLUDE_DIR})
target_link_libraries(saae_render PUBLIC saae_core glm::glm PRIVATE glfw PkgConfig::OSMESA)
# GLM: radians everywhere, depth in [-1, 1] as OpenGL expects.
target_compile_definitions(saae_render PUBLIC GLM_FORCE_RADIANS)
saae_warnings(saae_render)
saae_optimise(saae_render)
