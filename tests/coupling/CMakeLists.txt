rubble_test(test_coupler SOURCES test_coupler.cc LIBS rubble_test_doubles rubble_coupling)
rubble_test(test_breakage_run SOURCES test_breakage_run.cc
            LIBS rubble_dem rubble_fem rubble_adapters rubble_coupling)
rubble_test(test_breakage_measures SOURCES test_breakage_measures.cc LIBS rubble_core)
rubble_test(test_shear_summary SOURCES test_shear_summary.cc LIBS rubble_coupling)
