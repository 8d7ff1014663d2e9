# Every cli/*_cmd.cpp is one subcommand that registers itself (commands.hpp).
file(GLOB STENTSEW_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_cmd.cpp)
add_executable(stentsew main.cpp output.cpp ${STENTSEW_COMMAND_SOURCES})
target_include_directories(stentsew PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stentsew PRIVATE CLI11::CLI11 fmt::fmt)
foreach(module IN LISTS STENTSEW_MODULES)
  target_link_libraries(stentsew PRIVATE stentsew_${module})
endforeach()
target_compile_definitions(stentsew PRIVATE STENTSEW_VERSION="${PROJECT_VERSION}")
# build/stentsew, as the README and setup.sh use it.
set_target_properties(stentsew PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
