include(GoogleTest)

# stentsew_add_test(<name> <source>... LIBS <lib>...): one gtest executable, tests
# discovered into CTest. STENTSEW_TEST_DATA points at the source tree (designs/, share/).
function(stentsew_add_test name)
  cmake_parse_arguments(T "" "" "LIBS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE ${T_LIBS} stentsew_test_support GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

add_library(stentsew_test_support INTERFACE)
target_include_directories(stentsew_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(stentsew_test_support INTERFACE
  STENTSEW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  STENTSEW_BINARY="$<TARGET_FILE:stentsew>")
target_link_libraries(stentsew_test_support INTERFACE stentsew_geom GTest::gtest)

foreach(dir ${STENTSEW_MODULES} cli)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

if(STENTSEW_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
