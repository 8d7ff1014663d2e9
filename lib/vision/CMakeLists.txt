# Every .cpp of lib/vision belongs to the module (several people add files here).
file(GLOB STENTSEW_VISION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(stentsew_vision ${STENTSEW_VISION_SOURCES})
target_include_directories(stentsew_vision PUBLIC ${PROJECT_SOURCE_DIR}/lib)
target_include_directories(stentsew_vision SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(stentsew_vision PUBLIC stentsew_geom ${OpenCV_LIBS} PRIVATE fmt::fmt yaml-cpp NLopt::nlopt)
