# heed::web — the dashboard and Foxglove servers (Boost.Beast, header-only), the
# WebNode that feeds them from the transport, recording (heed::mcap) and replay.
# The front end is web/www (plain ES modules); its npm packages (three, uplot, and the
# test tools) are in web/package.json, installed by `npm ci` (deploy/install-deps.sh).
file(GLOB HEED_WEB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
heed_library(NAME web
  SOURCES ${HEED_WEB_SOURCES}
  PUBLIC_DEPS heed::core heed::mcap
  PRIVATE_DEPS Boost::boost nlohmann_json::nlohmann_json Threads::Threads)
# No Beast/Asio configuration macros here: tests include Beast too, and differently
# configured instantiations of its inline templates would break the ODR.
target_compile_definitions(heed_web PRIVATE HEED_WEB_ROOT="${CMAKE_CURRENT_SOURCE_DIR}")

heed_executable(NAME heed-web SOURCES app/main.cpp DEPS heed::web)
