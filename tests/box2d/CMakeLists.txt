rubble_test(test_box2d_engine SOURCES test_box2d_engine.cc LIBS rubble_dem)
