# Each tests/learn/*_test.cpp is one test executable (the statistics and the pipeline tests
# are written by different people); lib/demo provides the demonstration data when it exists.
file(GLOB STENTSEW_LEARN_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
set(learn_test_libs stentsew_learn)
if(TARGET stentsew_demo)
  list(APPEND learn_test_libs stentsew_demo)
endif()
foreach(src IN LISTS STENTSEW_LEARN_TESTS)
  get_filename_component(name ${src} NAME_WE)
  stentsew_add_test(learn_${name} ${src} LIBS ${learn_test_libs})
endforeach()
# The CLI tests run build/stentsew (STENTSEW_BINARY).
if(TARGET learn_learn_cli_test)
  add_dependencies(learn_learn_cli_test stentsew)
endif()
