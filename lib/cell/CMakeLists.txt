add_library(stentsew_cell io.cpp drivers.cpp marker_bodies.cpp)
target_include_directories(stentsew_cell PUBLIC ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(stentsew_cell PUBLIC stentsew_geom stentsew_robot stentsew_vision)
target_compile_definitions(stentsew_cell PRIVATE STENTSEW_SHARE_DIR="${STENTSEW_SHARE_DIR}")
