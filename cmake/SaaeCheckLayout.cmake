# cmake/SaaeCheckLayout.cmake: checks the layout rules of CONTRIBUTING.md
# ("Layout") on the source tree and fails with every broken rule named, file
# and line. Run as the CTest test `layout:includes`, or by hand:
#   cmake -DSRC=. -P cmake/SaaeCheckLayout.cmake
#
# The rules:
# - The layers: core <- render <- ui <- app. A file includes only its own
#   layer and the ones below it; app/cli and app/studio never include each
#   other.
# - Inside core, the folders in the order of SAAE_CORE_FOLDERS: a folder
#   includes only itself and the folders before it.
# - Inside render and ui, the sub-folders are below the folder's own files
#   for render (render/gl is the plumbing the renderer stands on, render/skin
#   the skinned characters' GPU side) and above
#   them for ui (ui/panels implements ui/panels.h).
# - core includes no GL, GLFW, GLM or ImGui header; render no ImGui; ui no
#   GLFW.
# - No folder holds more than 15 source files (.h, .cpp) at its own level.
if(NOT SRC)
  set(SRC ${CMAKE_CURRENT_LIST_DIR}/..)
endif()
get_filename_component(SRC "${SRC}" ABSOLUTE)

set(SAAE_CORE_FOLDERS base motion formats character retarget data nn model synthesis eval path)
set(SAAE_MAX_FILES_PER_FOLDER 15)

set(_errors "")
macro(_fail msg)
  string(APPEND _errors "  ${msg}\n")
endmacro()

# The rank of a core folder (its index in SAAE_CORE_FOLDERS), or -1.
function(_core_rank path out)
  set(rank -1)
  if(path MATCHES "^core/([a-z_]+)/")
    list(FIND SAAE_CORE_FOLDERS "${CMAKE_MATCH_1}" rank)
  endif()
  set(${out} ${rank} PARENT_SCOPE)
endfunction()

# The layer of a path: 0 core, 1 render, 2 ui, 3 app, -1 anything else.
function(_layer path out)
  set(layer -1)
  if(path MATCHES "^core/")
    set(layer 0)
  elseif(path MATCHES "^render/")
    set(layer 1)
  elseif(path MATCHES "^ui/")
    set(layer 2)
  elseif(path MATCHES "^app/")
    set(layer 3)
  endif()
  set(${out} ${layer} PARENT_SCOPE)
endfunction()

file(GLOB_RECURSE _sources RELATIVE "${SRC}" "${SRC}/core/*.h" "${SRC}/core/*.cpp" "${SRC}/render/*.h"
     "${SRC}/render/*.cpp" "${SRC}/ui/*.h" "${SRC}/ui/*.cpp" "${SRC}/app/*.h" "${SRC}/app/*.cpp")
list(SORT _sources)
if(NOT _sources)
  message(FATAL_ERROR "layout: no sources found under ${SRC}")
endif()

foreach(file IN LISTS _sources)
  _layer("${file}" from_layer)
  _core_rank("${file}" from_rank)
  if(file MATCHES "^core/[^/]+$")
    _fail("${file}: a core source outside the concern folders (${SAAE_CORE_FOLDERS})")
  endif()
  file(STRINGS "${SRC}/${file}" lines)
  set(line_no 0)
  foreach(line IN LISTS lines)
    math(EXPR line_no "${line_no} + 1")
    if(NOT line MATCHES "^[ \t]*#[ \t]*include[ \t]*([\"<])([^\">]+)[\">]")
      continue()
    endif()
    set(kind "${CMAKE_MATCH_1}")
    set(inc "${CMAKE_MATCH_2}")
    set(where "${file}:${line_no}")
    if(kind STREQUAL "<")
      if(from_layer EQUAL 0 AND inc MATCHES "^(GL/|GLFW/|glm/|imgui|backends/imgui|EGL/)")
        _fail("${where}: core includes <${inc}> (core is free of GL, GLFW, GLM and ImGui)")
      elseif(from_layer EQUAL 1 AND inc MATCHES "^(imgui|backends/imgui)")
        _fail("${where}: render includes <${inc}> (ImGui belongs to ui and app)")
      elseif(from_layer EQUAL 2 AND inc MATCHES "^GLFW/")
        _fail("${where}: ui includes <${inc}> (the window belongs to app/studio)")
      endif()
      continue()
    endif()
    _layer("${inc}" to_layer)
    if(to_layer EQUAL -1)
      continue()
    endif()
    if(to_layer GREATER from_layer)
      _fail("${where}: includes \"${inc}\", a layer above its own (core <- render <- ui <- app)")
      continue()
    endif()
    if(file MATCHES "^app/cli/" AND inc MATCHES "^app/studio/")
      _fail("${where}: the command line includes the studio's \"${inc}\"")
    elseif(file MATCHES "^app/studio/" AND inc MATCHES "^app/cli/")
      _fail("${where}: the studio includes the command line's \"${inc}\"")
    endif()
    if(from_layer EQUAL 0)
      _core_rank("${inc}" to_rank)
      if(to_rank EQUAL -1)
        _fail("${where}: includes \"${inc}\", which is in no core folder")
      elseif(to_rank GREATER from_rank)
        list(GET SAAE_CORE_FOLDERS ${from_rank} from_name)
        list(GET SAAE_CORE_FOLDERS ${to_rank} to_name)
        _fail("${where}: core/${from_name} includes \"${inc}\" of core/${to_name}, which comes after it")
      endif()
    endif()
    if(file MATCHES "^render/(gl|skin)/" AND inc MATCHES "^render/[^/]+$")
      _fail("${where}: includes the renderer's \"${inc}\" (render/gl and render/skin are below it)")
    endif()
    if(file MATCHES "^ui/[^/]+$" AND inc MATCHES "^ui/panels/")
      _fail("${where}: ui includes \"${inc}\" of ui/panels, which is above it")
    endif()
  endforeach()
endforeach()

# Folder sizes, counted at each folder's own level.
set(_dirs "")
foreach(file IN LISTS _sources)
  get_filename_component(dir "${file}" DIRECTORY)
  list(APPEND _dirs "${dir}")
endforeach()
list(REMOVE_DUPLICATES _dirs)
foreach(dir IN LISTS _dirs)
  file(GLOB here RELATIVE "${SRC}" "${SRC}/${dir}/*.h" "${SRC}/${dir}/*.cpp")
  list(LENGTH here count)
  if(count GREATER SAAE_MAX_FILES_PER_FOLDER)
    _fail("${dir}/: ${count} source files at its own level (at most ${SAAE_MAX_FILES_PER_FOLDER}; split it by concern)")
  endif()
endforeach()

list(LENGTH _sources n)
if(_errors)
  message(FATAL_ERROR "layout: the rules of CONTRIBUTING.md are broken:\n${_errors}")
endif()
message(STATUS "layout: ${n} sources in ${SRC} keep the layering and folder rules")
