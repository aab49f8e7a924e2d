cmake_minimum_required(VERSION 3.18)
project(wheelchair_vs VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(WVS_BUILD_TESTS "Build the C++ unit tests (ctest)" OFF)
option(WVS_BUILD_PYTHON "Build the pybind11 module" ON)
option(WVS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

find_package(VISP 3.5 REQUIRED COMPONENTS visp_core visp_vs visp_visual_features visp_robot)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d ximgproc)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

set(WVS_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(WVS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# One static library per layer, each folder cpp/{include/wheelchair_vs,src}/<layer>; a layer links only the
# layers below it, so a wrong-way include fails to link (docs/architecture.md):
#   wvs_base (error, camera model, interval, the feature vector s, the camera mount)
#     <- wvs_perception (image -> corridor features, §4)   <- wvs_control (the law, §5)   <- wvs_safety
#     <- wvs_core (the per-frame pipeline: perception + law)
#   wvs_sim (the simulator's world, renderer and ground truth), linked by the tests and the bindings only.
function(wvs_layer name)
  cmake_parse_arguments(L "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} STATIC ${L_SOURCES})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cpp/include)
  target_link_libraries(${name} PUBLIC ${L_DEPS})
  target_compile_options(${name} PRIVATE ${WVS_WARNINGS})
endfunction()

file(GLOB WVS_BASE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/error.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/camera_model.cpp ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/interval.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/features.cpp ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/camera_mount.cpp)
wvs_layer(wvs_base SOURCES ${WVS_BASE_SOURCES} DEPS ${OpenCV_LIBS} Eigen3::Eigen)
# ViSP and OpenCV headers are third-party: include them as system headers so our warnings stay ours.
target_include_directories(wvs_base SYSTEM PUBLIC ${VISP_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(wvs_base PUBLIC ${VISP_LIBRARIES})
foreach(layer perception control safety sim)
  file(GLOB WVS_${layer}_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/${layer}/*.cpp)
endforeach()
wvs_layer(wvs_perception SOURCES ${WVS_perception_SOURCES} DEPS wvs_base)
wvs_layer(wvs_control SOURCES ${WVS_control_SOURCES} DEPS wvs_base)
wvs_layer(wvs_safety SOURCES ${WVS_safety_SOURCES} DEPS wvs_control)
wvs_layer(wvs_core SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/pipeline.cpp DEPS wvs_perception wvs_control wvs_safety)
wvs_layer(wvs_sim SOURCES ${WVS_sim_SOURCES} DEPS wvs_perception)

if(WVS_BUILD_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.12 CONFIG REQUIRED)
  file(GLOB WVS_BINDINGS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/bindings/*.cpp)
  pybind11_add_module(_core ${WVS_BINDINGS})
  target_link_libraries(_core PRIVATE wvs_core wvs_sim)
  target_compile_options(_core PRIVATE -Wall -Wextra)
  target_compile_definitions(_core PRIVATE WVS_VERSION="${PROJECT_VERSION}")
  install(TARGETS _core LIBRARY DESTINATION wheelchair_vs)
endif()

if(WVS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB WVS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/tests/test_*.cpp)
  add_executable(wvs_tests ${WVS_TESTS})
  target_link_libraries(wvs_tests PRIVATE wvs_core wvs_sim GTest::gtest_main)
  target_compile_options(wvs_tests PRIVATE ${WVS_WARNINGS})
  target_compile_definitions(wvs_tests PRIVATE WVS_SHARED_DATA="${CMAKE_CURRENT_SOURCE_DIR}/../shared/data")
  gtest_discover_tests(wvs_tests DISCOVERY_TIMEOUT 60)
endif()
