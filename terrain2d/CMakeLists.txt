# Placeholder until its issue lands: an interface target so that the layout and the
# footholds::terrain2d name exist from the start.
footholds_library(terrain2d HEADERS profile.h)
target_link_libraries(footholds_terrain2d INTERFACE footholds::capture)
