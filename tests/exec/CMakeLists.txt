stentsew_add_test(exec_test arm_history_test.cpp hand_eye_correction_test.cpp needle_grip_test.cpp io_test.cpp
  slot_estimate_test.cpp
  settle_verdict_test.cpp mandrel_keep_out_test.cpp
  LIBS stentsew_exec stentsew_sim stentsew_robot stentsew_vision stentsew_geom fmt::fmt yaml-cpp)
stentsew_add_test(run_cli_test run_cli_test.cpp LIBS stentsew_exec fmt::fmt yaml-cpp)
add_dependencies(run_cli_test stentsew)
stentsew_add_test(run_fault_test run_fault_test.cpp LIBS stentsew_exec fmt::fmt yaml-cpp)
add_dependencies(run_fault_test stentsew)

# The executor never sees the simulator's ground truth: lib/exec links and includes nothing
# of lib/sim (checked on the target's link interface and on the sources' includes).
get_target_property(STENTSEW_EXEC_LINKS stentsew_exec LINK_LIBRARIES)
add_test(NAME exec_does_not_depend_on_sim
  COMMAND ${CMAKE_COMMAND} -DSOURCES=${PROJECT_SOURCE_DIR}/lib/exec "-DLINKS=${STENTSEW_EXEC_LINKS}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_no_sim.cmake)
