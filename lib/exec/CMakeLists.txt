# stentsew_exec: the executor (stitch-cycle state machine, look-and-move servoing, failure
# detection and recovery, journal and report). It drives a cell only through lib/cell's
# interfaces and never links lib/sim (tests/exec/dependency_test checks this).
file(GLOB STENTSEW_EXEC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(stentsew_exec ${STENTSEW_EXEC_SOURCES})
target_include_directories(stentsew_exec PUBLIC ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(stentsew_exec
  PUBLIC stentsew_geom stentsew_cell stentsew_program stentsew_vision stentsew_robot
  PRIVATE fmt::fmt yaml-cpp ${OpenCV_LIBS})
