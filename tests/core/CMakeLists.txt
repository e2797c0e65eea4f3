heed_test(NAME core_config_test SOURCES config_test.cpp DEPS heed::core nlohmann_json::nlohmann_json)
heed_test(NAME core_inproc_transport_test SOURCES inproc_transport_test.cpp DEPS heed::core)
