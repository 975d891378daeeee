ascari_add_control_law(beacon beacon.cpp)
install(TARGETS beacon LIBRARY DESTINATION ${ASCARI_PLUGIN_SUBDIR})
