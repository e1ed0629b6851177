# render: the OpenGL skeleton renderer and its context backends (GLFW window,
# OSMesa headless). Depends on core; never on ImGui.
# (Filled in by the [render] work; until then an interface library.)
add_library(saae_render INTERFACE)
target_link_libraries(saae_render INTERFACE saae_core)
