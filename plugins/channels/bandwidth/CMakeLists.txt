ascari_add_plugin(bandwidth bandwidth.cpp)
install(TARGETS bandwidth LIBRARY DESTINATION ${ASCARI_PLUGIN_SUBDIR})
