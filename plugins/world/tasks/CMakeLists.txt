# The TASKS reader and the messages are shared with the task_assignment law (plugins/shared/tasks).
ascari_add_plugin(tasks tasks.cpp ../../shared/tasks/task_board.cpp)
target_include_directories(tasks PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../shared)
install(TARGETS tasks LIBRARY DESTINATION ${ASCARI_PLUGIN_SUBDIR})
