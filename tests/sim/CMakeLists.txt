# Each tests/sim/*_test.cpp is one test executable.
file(GLOB STENTSEW_SIM_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src IN LISTS STENTSEW_SIM_TESTS)
  get_filename_component(name ${src} NAME_WE)
  stentsew_add_test(sim_${name} ${src} LIBS stentsew_sim ${OpenCV_LIBS})
endforeach()
