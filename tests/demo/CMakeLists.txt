stentsew_add_test(demo_test
  io_test.cpp
  filter_test.cpp
  segmentation_test.cpp
  primitive_frames_test.cpp
  dtw_test.cpp
  synthesiser_test.cpp
  demonstrated_stitch_test.cpp
  LIBS stentsew_demo fmt::fmt)
# The synth-demos command and the shipped demonstration set (runs build/stentsew).
stentsew_add_test(demo_cli_test synth_demos_cmd_test.cpp LIBS stentsew_demo)
add_dependencies(demo_cli_test stentsew)
