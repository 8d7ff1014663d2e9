stentsew_add_test(geom_test so3_test.cpp pose_test.cpp frame_graph_test.cpp yaml_io_test.cpp cylinder_test.cpp
  LIBS stentsew_geom)
