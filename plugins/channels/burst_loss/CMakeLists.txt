ascari_add_plugin(burst_loss burst_loss.cpp)
install(TARGETS burst_loss LIBRARY DESTINATION ${ASCARI_PLUGIN_SUBDIR})
