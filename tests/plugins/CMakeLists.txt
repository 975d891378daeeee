# Plugins that misbehave on purpose, built next to the tests (not installed).
set(ASCARI_PLUGIN_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
ascari_add_control_law(throwing_law throwing_law.cpp)
ascari_add_control_law(nan_law nan_law.cpp)
ascari_add_control_law(counting_law counting_law.cpp)
ascari_add_plugin(wrong_abi wrong_abi.cpp)
add_library(no_entry MODULE no_entry.cpp)
set_target_properties(no_entry PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
add_custom_target(ascari_test_plugins DEPENDS throwing_law nan_law counting_law wrong_abi no_entry)
