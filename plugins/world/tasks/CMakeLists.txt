ascari_add_plugin(tasks tasks.cpp)
install(TARGETS tasks LIBRARY DESTINATION ${ASCARI_PLUGIN_SUBDIR})
