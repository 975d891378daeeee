ascari_add_control_law(go_to_goal go_to_goal.cpp)
install(TARGETS go_to_goal LIBRARY DESTINATION ${ASCARI_PLUGIN_SUBDIR})
