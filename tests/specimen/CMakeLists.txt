# Specimen scenes end to end ([specimen], rubble/specimen.h): a small Brazilian run that must
# break along the loaded diameter and write its files, the probes against the closed form,
# and the scene errors of [specimen].
rubble_test(test_specimen SOURCES test_specimen.cc
            LIBS rubble_adapters rubble_fem nlohmann_json::nlohmann_json)
