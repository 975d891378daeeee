ascari_add_plugin(radio radio.cpp)
install(TARGETS radio LIBRARY DESTINATION ${ASCARI_PLUGIN_SUBDIR})
