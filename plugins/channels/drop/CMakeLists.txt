ascari_add_plugin(drop drop.cpp)
install(TARGETS drop LIBRARY DESTINATION ${ASCARI_PLUGIN_SUBDIR})
