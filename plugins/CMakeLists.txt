# Bundled plugins, written only against the public plugin API, as a user would write them.
foreach(plugin controllers/go_to_goal controllers/beacon controllers/consensus controllers/rendezvous controllers/collision_avoidance controllers/traffic_control
               controllers/task_assignment world/traffic_map world/tasks dynamics/unicycle
               channels/ideal channels/range channels/drop channels/delay channels/bandwidth
               channels/burst_loss channels/radio channels/schedule channels/line_of_sight)
  add_subdirectory(${plugin})
endforeach()
