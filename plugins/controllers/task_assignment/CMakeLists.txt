# task_board and the messages are shared with the tasks world plugin (plugins/world/tasks).
ascari_add_control_law(task_assignment task_assignment.cpp ../../shared/tasks/task_board.cpp)
target_include_directories(task_assignment PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../shared)
install(TARGETS task_assignment LIBRARY DESTINATION ${ASCARI_PLUGIN_SUBDIR})
