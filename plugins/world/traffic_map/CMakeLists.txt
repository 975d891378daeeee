# The map reader is shared with the traffic_control law (plugins/shared/traffic).
ascari_add_plugin(traffic_map traffic_map.cpp occupancy.cpp ../../shared/traffic/traffic_map.cpp)
target_include_directories(traffic_map PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../shared)
install(TARGETS traffic_map LIBRARY DESTINATION ${ASCARI_PLUGIN_SUBDIR})
