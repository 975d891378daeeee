ascari_add_plugin(ideal ideal.cpp)
install(TARGETS ideal LIBRARY DESTINATION ${ASCARI_PLUGIN_SUBDIR})
