# Bundled plugins, written only against the public plugin API, as a user would write them.
foreach(plugin controllers/go_to_goal dynamics/unicycle)
  add_subdirectory(${plugin})
endforeach()
