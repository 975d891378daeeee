# The plugin API headers every plugin author sees (installed), shared by all plugin kinds.
add_library(ascari_plugin_api INTERFACE)
add_library(ascari::plugin_api ALIAS ascari_plugin_api)
target_include_directories(ascari_plugin_api INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/agent/include>
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/comm/include>
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/server/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(ascari_plugin_api INTERFACE cxx_std_20)
target_link_libraries(ascari_plugin_api INTERFACE cereal::cereal)
set_target_properties(ascari_plugin_api PROPERTIES EXPORT_NAME plugin_api)
install(TARGETS ascari_plugin_api EXPORT ascariTargets)
install(DIRECTORY include/ascari DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# The simulator's core: the world config, expressions, integration, the state database and
# the plugin loader.
add_library(ascari_core STATIC
  src/diagnostics.cpp
  src/digest.cpp
  src/expression.cpp
  src/integration.cpp
  src/plugin_loader.cpp
  src/state_database.cpp
  src/world_loader.cpp)
target_include_directories(ascari_core PUBLIC src)
target_link_libraries(ascari_core PUBLIC ascari_plugin_api PRIVATE yaml-cpp muparser::muparser ${CMAKE_DL_LIBS})
target_compile_definitions(ascari_core PRIVATE ASCARI_PLUGIN_SUBDIR="${ASCARI_PLUGIN_SUBDIR}")
