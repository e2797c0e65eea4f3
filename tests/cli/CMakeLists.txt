# The launcher and the CLI, driven as a user drives them: through the heed binary.
add_test(NAME cli_launcher COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/launcher_test.sh $<TARGET_FILE:heed>)
set_tests_properties(cli_launcher PROPERTIES TIMEOUT 60 LABELS integration
  ENVIRONMENT "HEED_ROOT=${CMAKE_SOURCE_DIR}")
