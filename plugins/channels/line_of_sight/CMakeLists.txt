ascari_add_plugin(line_of_sight line_of_sight.cpp)
install(TARGETS line_of_sight LIBRARY DESTINATION ${ASCARI_PLUGIN_SUBDIR})
