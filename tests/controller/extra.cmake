# controller_fig6: writes the Fig. 6 replica's fixture (fixtures/give_fig6.csv) and
# its picture (docs/attention/give_fig6.png). Not a test; run it after retuning GIVE.
heed_executable(NAME controller_fig6 SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/fig6_tool.cpp
  DEPS heed::controller)
target_compile_definitions(controller_fig6 PRIVATE HEED_SOURCE_ROOT="${HEED_SOURCE_ROOT}")
