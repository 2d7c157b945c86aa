# The detector: ONNX boxes by the portable engine (portable/) or OpenCV DNN (only box_detector.cpp
# sees OpenCV), 3-D positions from depth, the LCM shell. The tools that make its training data and
# evaluate it on simulator scenes are in sim/eval/detector/.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc dnn)
find_package(Protobuf REQUIRED)

# The portable engine's convolution, one source built per instruction set (mpcde/cpu_build);
# its vector widths follow the build (portable/conv_kernel.cpp).
mpcde_add_cpu_builds(mpcde_conv SOURCES portable/conv_kernel.cpp)
if(MPCDE_FUZZ)
  # Fuzzing covers its bounds (AddressSanitizer stays), not its branches: coverage counters in
  # its inner loop would make the detector's harness run a few images a minute.
  foreach(build IN LISTS MPCDE_CPU_BUILDS)
    target_compile_options(mpcde_conv_${build} PRIVATE -fno-sanitize=fuzzer-no-link)
  endforeach()
endif()

add_library(mpcde_detector_algo box_detector.cpp localization.cpp portable/portable_net.cpp portable/onnx_subset.proto
  ${mpcde_conv_OBJECTS})
protobuf_generate(TARGET mpcde_detector_algo LANGUAGE cpp)
target_include_directories(mpcde_detector_algo PUBLIC include PRIVATE portable ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(mpcde_detector_algo PUBLIC Eigen3::Eigen mpcde_cpu_build
  PRIVATE opencv_core opencv_imgproc opencv_dnn protobuf::libprotobuf)
target_compile_definitions(mpcde_detector_algo PRIVATE
  MPCDE_DETECTOR_MODEL="${CMAKE_CURRENT_SOURCE_DIR}/model/drone_detector.onnx")

add_library(mpcde_detector detector_module.cpp)
target_link_libraries(mpcde_detector PUBLIC mpcde_detector_algo mpcde_runtime)

add_executable(mpcde-detector main.cpp)
target_link_libraries(mpcde-detector PRIVATE mpcde_detector)

# Small ONNX models built in code (testing/include/.../onnx_models.hpp), for the tests and the
# fuzzer.
add_library(mpcde_detector_test_models INTERFACE)
target_include_directories(mpcde_detector_test_models INTERFACE testing/include ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(mpcde_detector_test_models INTERFACE mpcde_detector_algo protobuf::libprotobuf)

mpcde_add_test(detector_test SOURCES localization_test.cpp portable/portable_net_test.cpp
  LIBS mpcde_detector_algo mpcde_detector_test_models opencv_dnn)
target_compile_definitions(detector_test PRIVATE
  MPCDE_DETECTOR_MODEL="${CMAKE_CURRENT_SOURCE_DIR}/model/drone_detector.onnx")
# Its float reference of the kernel's arithmetic keeps every multiply and add apart, as the kernel.
target_compile_options(detector_test PRIVATE -ffp-contract=off)
