# ascari-gui: the launcher (config, agents, speed; server, agent processes and viewers as
# child processes; pause, step and resume through the control channel), and ascari-control,
# the control channel from a shell. The library holds everything, so that tests drive the
# very window users see.
add_library(ascari_gui STATIC
  src/child_process.cpp
  src/control_client.cpp
  src/gui_cli.cpp
  src/launcher_window.cpp
  src/run_config.cpp)
set_target_properties(ascari_gui PROPERTIES AUTOMOC ON)
target_include_directories(ascari_gui PUBLIC src)
target_link_libraries(ascari_gui PUBLIC ascari_viewer PRIVATE yaml-cpp)
target_compile_definitions(ascari_gui PRIVATE ASCARI_VERSION="${PROJECT_VERSION}")

add_executable(ascari-gui main.cpp)
target_link_libraries(ascari-gui PRIVATE ascari_gui)
add_executable(ascari-control control_main.cpp)
target_link_libraries(ascari-control PRIVATE ascari_gui)
# The GUI starts these from its own folder.
add_dependencies(ascari-gui ascari-server ascari-agent ascari-viewer)
install(TARGETS ascari-gui ascari-control)
