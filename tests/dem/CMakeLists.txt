rubble_test(test_polygon_engine SOURCES test_polygon_engine.cc LIBS rubble_dem)
rubble_test(test_biaxial SOURCES test_biaxial.cc LIBS rubble_dem rubble_adapters)
