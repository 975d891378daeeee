# The map reader is shared with the traffic_map world plugin (plugins/shared/traffic).
ascari_add_control_law(traffic_control traffic_control.cpp ../../shared/traffic/traffic_map.cpp)
target_include_directories(traffic_control PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../shared)
install(TARGETS traffic_control LIBRARY DESTINATION ${ASCARI_PLUGIN_SUBDIR})
