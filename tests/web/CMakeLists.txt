# Tests of heed::web: gtest programs (*_test.cpp: commands, MCAP, the servers over
# real sockets on 127.0.0.1) and, in extra.cmake, the scripted system and the Node
# tests (Foxglove client, @mcap/core reader, Playwright + Chromium dashboard).
heed_module_tests(web DEPS Boost::boost nlohmann_json::nlohmann_json)
