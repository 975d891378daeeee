ascari_add_plugin(unicycle unicycle.cpp)
install(TARGETS unicycle LIBRARY DESTINATION ${ASCARI_PLUGIN_SUBDIR})
