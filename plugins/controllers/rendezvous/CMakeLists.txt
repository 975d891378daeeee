ascari_add_control_law(rendezvous rendezvous.cpp)
install(TARGETS rendezvous LIBRARY DESTINATION ${ASCARI_PLUGIN_SUBDIR})
