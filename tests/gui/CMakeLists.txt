# ascari-gui and ascari-control: which agents take part, and a whole scenario driven through
# the window users see (start, speed, pause, step, viewers, stop) that leaves no process behind.
ascari_add_qt_test(test_gui test_run_config.cpp test_launcher.cpp test_control_cli.cpp)
target_link_libraries(test_gui PRIVATE ascari_gui)
add_dependencies(test_gui ascari-control)
