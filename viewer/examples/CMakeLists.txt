# The viewer's worked example: a control law that publishes drawings (patrol) and the world of
# the screenshots in docs/viewer-and-gui.md (showcase.yaml), which the tests run too.
add_subdirectory(patrol)
