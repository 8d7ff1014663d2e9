# stentsew_demo: demonstration files, filtering, segmentation into primitives, DTW and the
# demonstration synthesiser. Uses lib/vision only for the needle model (a header-level
# data type plus its small .cpp).
add_library(stentsew_demo
  demonstration.cpp
  io.cpp
  filter.cpp
  segmentation.cpp
  primitive_frames.cpp
  dtw.cpp
  synthesiser.cpp
  demonstrated_stitch.cpp)
target_include_directories(stentsew_demo PUBLIC ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(stentsew_demo PUBLIC stentsew_geom stentsew_vision PRIVATE yaml-cpp fmt::fmt)
