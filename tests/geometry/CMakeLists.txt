# Shared geometry: polygons, overlap (contact), splitting (breakage), particle generation.
rubble_test(test_convex_polygon SOURCES test_convex_polygon.cc LIBS rubble_core)
rubble_test(test_overlap SOURCES test_overlap.cc LIBS rubble_core)
rubble_test(test_split SOURCES test_split.cc LIBS rubble_core)
rubble_test(test_particle_generator SOURCES test_particle_generator.cc LIBS rubble_core)
rubble_test(test_convex_hull SOURCES test_convex_hull.cc LIBS rubble_core)
