# ascari-viewer: the 2D viewer, a passive observer of a running server or a player of record
# files. The library holds the scene, its painter, the widgets and the command line, so that
# tests render exactly what the program shows.
add_library(ascari_viewer STATIC
  src/observer_client.cpp
  src/record_replay.cpp
  src/scene.cpp
  src/scene_painter.cpp
  src/viewer_cli.cpp
  src/viewer_window.cpp
  src/world_view.cpp)
set_target_properties(ascari_viewer PROPERTIES AUTOMOC ON)
target_include_directories(ascari_viewer PUBLIC src)
target_link_libraries(ascari_viewer PUBLIC ascari_server Qt5::Widgets Qt5::Network)
target_compile_definitions(ascari_viewer PRIVATE ASCARI_VERSION="${PROJECT_VERSION}")

add_executable(ascari-viewer main.cpp)
target_link_libraries(ascari-viewer PRIVATE ascari_viewer)
install(TARGETS ascari-viewer)
add_subdirectory(examples)
