# Each tests/vision/*_test.cpp is one test executable; the renderer (lib/sim) provides
# images with ground truth when it exists.
file(GLOB STENTSEW_VISION_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
set(vision_test_libs stentsew_vision)
if(TARGET stentsew_sim)
  list(APPEND vision_test_libs stentsew_sim)
endif()
foreach(src IN LISTS STENTSEW_VISION_TESTS)
  get_filename_component(name ${src} NAME_WE)
  stentsew_add_test(vision_${name} ${src} LIBS ${vision_test_libs})
endforeach()
if(TARGET stentsew AND TARGET vision_detect_cli_test)
  add_dependencies(vision_detect_cli_test stentsew)
endif()
