# stentsew_program: the stitch program (model, compile checks, YAML schema, digests).
file(GLOB STENTSEW_PROGRAM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(stentsew_program ${STENTSEW_PROGRAM_SOURCES})
target_include_directories(stentsew_program PUBLIC ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(stentsew_program
  PUBLIC stentsew_geom stentsew_plan stentsew_learn stentsew_cell stentsew_robot stentsew_vision stentsew_demo
  PRIVATE fmt::fmt yaml-cpp OpenSSL::Crypto)
