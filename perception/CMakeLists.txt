# Placeholder until its issue lands: an interface target so that the layout and the
# footholds::perception name exist from the start.
footholds_library(perception)
target_link_libraries(footholds_perception INTERFACE footholds::capture)
