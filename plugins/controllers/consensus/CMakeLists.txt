ascari_add_control_law(consensus consensus.cpp)
install(TARGETS consensus LIBRARY DESTINATION ${ASCARI_PLUGIN_SUBDIR})
