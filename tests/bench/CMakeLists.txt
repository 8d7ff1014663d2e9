# Micro-benchmarks (Google Benchmark), built apart from the unit tests and not run by CTest.
# Run e.g.: build/tests/bench/bench_ik --benchmark_repetitions=5
find_package(benchmark REQUIRED)

# stentsew_add_bench(<name> <source>... LIBS <lib>...): one benchmark executable.
# STENTSEW_SOURCE_DIR points at the source tree (share/, designs/).
function(stentsew_add_bench name)
  cmake_parse_arguments(B "" "" "LIBS" ${ARGN})
  add_executable(${name} ${B_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE ${B_LIBS} benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE STENTSEW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
endfunction()

stentsew_add_bench(bench_ik ik_bench.cpp LIBS stentsew_robot)
stentsew_add_bench(bench_plan plan_bench.cpp
  LIBS stentsew_design stentsew_mesh stentsew_plan stentsew_cell)
if(TARGET stentsew_sim)  # the tracking benchmark runs on rendered frames
  stentsew_add_bench(bench_tracking tracking_bench.cpp LIBS stentsew_vision stentsew_sim stentsew_cell)
endif()
stentsew_add_bench(bench_gmm gmm_bench.cpp LIBS stentsew_learn)
# Driver of gmm_sklearn.py (the cross-check of EM against scikit-learn); not a benchmark.
add_executable(bench_gmm_fit gmm_fit_driver.cpp)
target_link_libraries(bench_gmm_fit PRIVATE stentsew_learn)
target_include_directories(bench_gmm_fit PRIVATE ${PROJECT_SOURCE_DIR}/tests)
stentsew_add_bench(bench_demo demo_bench.cpp LIBS stentsew_demo)
stentsew_add_bench(bench_sim sim_bench.cpp LIBS stentsew_sim stentsew_design stentsew_cell stentsew_vision)
stentsew_add_bench(bench_vision vision_bench.cpp LIBS stentsew_sim stentsew_vision stentsew_cell)
stentsew_add_bench(bench_render render_bench.cpp LIBS stentsew_sim ${OpenCV_LIBS})
stentsew_add_bench(bench_needle needle_bench.cpp LIBS stentsew_sim stentsew_vision ${OpenCV_LIBS})
stentsew_add_bench(bench_compile compile_bench.cpp LIBS stentsew_program stentsew_demo stentsew_design GTest::gtest)
