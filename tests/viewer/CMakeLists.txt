# The viewer and the observer port: a known world rendered and its pixels checked, the observer
# frames, observers of live servers (they see the record's states; bad, vanishing and frozen
# ones change nothing), the control channel, and ascari-viewer's command line. Headless: Qt's
# offscreen platform.

# A GoogleTest executable with a QApplication (see qt_main.cpp); tests/gui uses it too.
function(ascari_add_qt_test name)
  add_executable(${name} ${ARGN} ${PROJECT_SOURCE_DIR}/tests/viewer/qt_main.cpp ${PROJECT_SOURCE_DIR}/tests/viewer/live_server.cpp)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/viewer)
  target_link_libraries(${name} PRIVATE ascari_test_support GTest::gtest)
  target_compile_definitions(${name} PRIVATE
    ASCARI_TEST_DATA_DIR="${ASCARI_TEST_DATA_DIR}"
    ASCARI_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  add_dependencies(${name} ascari-server ascari-agent ascari-launch ascari-viewer go_to_goal beacon range drop patrol)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60 ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
endfunction()

ascari_add_qt_test(test_viewer test_scene_render.cpp test_observer_format.cpp test_observers_live.cpp test_viewer_cli.cpp)
target_link_libraries(test_viewer PRIVATE ascari_viewer)
