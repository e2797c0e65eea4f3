# Helpers shared by every module's CMakeLists.txt.

# Warnings for heed's own targets (not for generated code).
function(heed_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
    -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual
    -Wno-missing-field-initializers)
  if(HEED_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# heed_library(NAME module SOURCES ... DEPS ...) -> target heed_<module>, alias heed::<module>
function(heed_library)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(heed_${ARG_NAME} STATIC ${ARG_SOURCES})
  add_library(heed::${ARG_NAME} ALIAS heed_${ARG_NAME})
  target_include_directories(heed_${ARG_NAME} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(heed_${ARG_NAME} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  set_target_properties(heed_${ARG_NAME} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  heed_warnings(heed_${ARG_NAME})
endfunction()

# heed_executable(NAME exe SOURCES ... DEPS ...)
function(heed_executable)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;DEPS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS})
  heed_warnings(${ARG_NAME})
endfunction()

# heed_test(NAME test SOURCES ... DEPS ... [LABELS ...] [TIMEOUT s])
function(heed_test)
  cmake_parse_arguments(ARG "" "NAME;TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  heed_warnings(${ARG_NAME})
  include(GoogleTest)
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  gtest_discover_tests(${ARG_NAME} DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}"
    ENVIRONMENT "HEED_ROOT=${CMAKE_SOURCE_DIR}")
endfunction()

# heed_module_tests(module [DEPS ...]): one gtest program per *_test.cpp in the
# calling folder, linked against heed::<module>; extra.cmake, if present, adds more.
function(heed_module_tests module)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
  foreach(src ${tests})
    get_filename_component(stem ${src} NAME_WE)
    heed_test(NAME ${module}_${stem} SOURCES ${src} DEPS heed::${module} ${ARG_DEPS})
  endforeach()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/extra.cmake)
    include(${CMAKE_CURRENT_SOURCE_DIR}/extra.cmake)
  endif()
endfunction()
