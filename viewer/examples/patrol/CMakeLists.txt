ascari_add_control_law(patrol patrol.cpp)
