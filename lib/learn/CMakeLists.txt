# Every .cpp of lib/learn belongs to the module (the statistics and the pipeline are written
# by different people).
file(GLOB STENTSEW_LEARN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
find_package(Threads REQUIRED)
add_library(stentsew_learn ${STENTSEW_LEARN_SOURCES})
target_include_directories(stentsew_learn PUBLIC ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(stentsew_learn PUBLIC stentsew_geom Eigen3::Eigen PRIVATE fmt::fmt yaml-cpp Threads::Threads)
if(TARGET stentsew_demo)
  target_link_libraries(stentsew_learn PUBLIC stentsew_demo)
endif()
# The primitives file records each trial's sha256 (learn/io.cpp).
target_link_libraries(stentsew_learn PRIVATE OpenSSL::Crypto)
