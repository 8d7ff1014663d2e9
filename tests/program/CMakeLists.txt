stentsew_add_test(program_test compile_test.cpp timing_test.cpp io_test.cpp needle_circle_test.cpp
  LIBS stentsew_program stentsew_plan stentsew_learn stentsew_demo stentsew_cell stentsew_design fmt::fmt yaml-cpp)
stentsew_add_test(compile_cli_test compile_cli_test.cpp
  LIBS stentsew_program stentsew_plan stentsew_learn stentsew_demo stentsew_cell stentsew_design fmt::fmt yaml-cpp)
add_dependencies(compile_cli_test stentsew)
