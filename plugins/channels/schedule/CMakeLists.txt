ascari_add_plugin(schedule schedule.cpp)
install(TARGETS schedule LIBRARY DESTINATION ${ASCARI_PLUGIN_SUBDIR})
