# Builds one ASCARI plugin (control law, dynamics or channel) as a dlopen-able module named
# <name>.so, so that a config can refer to it by name or path. Works in the ASCARI tree and
# out of it, after find_package(ascari).
function(ascari_add_plugin name)
  add_library(${name} MODULE ${ARGN})
  if(TARGET ascari::plugin_api)
    target_link_libraries(${name} PRIVATE ascari::plugin_api)
  else()
    target_link_libraries(${name} PRIVATE ascari_plugin_api)
  endif()
  set_target_properties(${name} PROPERTIES
    PREFIX ""
    CXX_STANDARD 20
    CXX_STANDARD_REQUIRED ON
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  if(DEFINED ASCARI_PLUGIN_OUTPUT_DIRECTORY)
    set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${ASCARI_PLUGIN_OUTPUT_DIRECTORY}")
  endif()
endfunction()

function(ascari_add_control_law name)
  ascari_add_plugin(${name} ${ARGN})
endfunction()
