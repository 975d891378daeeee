ascari_add_plugin(delay delay.cpp)
install(TARGETS delay LIBRARY DESTINATION ${ASCARI_PLUGIN_SUBDIR})
