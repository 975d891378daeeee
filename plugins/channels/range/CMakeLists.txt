ascari_add_plugin(range range.cpp)
install(TARGETS range LIBRARY DESTINATION ${ASCARI_PLUGIN_SUBDIR})
