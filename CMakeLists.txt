cmake_minimum_required(VERSION 3.20)
project(stentsew VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(STENTSEW_BUILD_TESTS "Build the unit and end-to-end tests" ON)
option(STENTSEW_BUILD_BENCH "Build the benchmarks in tests/bench" ON)

add_compile_options(-Wall -Wextra -Wpedantic)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(CGAL REQUIRED)
find_package(assimp REQUIRED)
find_package(NLopt REQUIRED)
find_package(urdfdom REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs calib3d video videoio aruco)

# Where the executable finds share/ (cell files, robot models) when run from the build tree.
set(STENTSEW_SHARE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/share")

# The lib/ modules in dependency order (DESIGN.md): each defines the target stentsew_<module>.
set(STENTSEW_MODULES)
foreach(module geom design mesh robot demo vision plan learn cell program sim exec)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/lib/${module}/CMakeLists.txt)
    add_subdirectory(lib/${module})
    list(APPEND STENTSEW_MODULES ${module})
  endif()
endforeach()
add_subdirectory(cli)

if(STENTSEW_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
