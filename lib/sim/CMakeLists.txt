# The simulation module: the renderer now, the simulated cell (issue 6) later. Every .cpp
# of lib/sim belongs to it.
file(GLOB STENTSEW_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
find_package(Threads REQUIRED)
add_library(stentsew_sim ${STENTSEW_SIM_SOURCES})
target_include_directories(stentsew_sim PUBLIC ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(stentsew_sim PUBLIC stentsew_vision stentsew_cell stentsew_geom
  PRIVATE ${OpenCV_LIBS} Threads::Threads)
