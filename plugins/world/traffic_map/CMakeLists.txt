ascari_add_plugin(traffic_map traffic_map.cpp)
install(TARGETS traffic_map LIBRARY DESTINATION ${ASCARI_PLUGIN_SUBDIR})
