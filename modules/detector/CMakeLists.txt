# The detector: ONNX boxes by the portable engine (portable/) or OpenCV DNN (only box_detector.cpp
# sees OpenCV), 3-D positions from depth, the LCM shell. The tools that make its training data and
# evaluate it on simulator scenes are in sim/eval/detector/.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc dnn)
find_package(Protobuf REQUIRED)

# The portable engine's convolution, one source built per instruction set: NAME, vector LANES
# (floats), PIXELS of a row at once, and the flags. No contraction into fused multiply-adds in
# any, so that their results are bit-identical (portable/conv_kernel.hpp).
set(MPCDE_CONV_OBJECTS)
function(mpcde_conv_build name lanes pixels)
  add_library(mpcde_${name} OBJECT portable/conv_kernel.cpp)
  target_compile_definitions(mpcde_${name} PRIVATE MPCDE_CONV_KERNEL=${name} MPCDE_CONV_LANES=${lanes}
                                                   MPCDE_CONV_PIXELS=${pixels})
  target_compile_options(mpcde_${name} PRIVATE ${ARGN} -ffp-contract=off)
  set_target_properties(mpcde_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  if(MPCDE_FUZZ)
    # Fuzzing covers its bounds (AddressSanitizer stays), not its branches: coverage counters in
    # its inner loop would make the detector's harness run a few images a minute.
    target_compile_options(mpcde_${name} PRIVATE -fno-sanitize=fuzzer-no-link)
  endif()
  set(MPCDE_CONV_OBJECTS ${MPCDE_CONV_OBJECTS} $<TARGET_OBJECTS:mpcde_${name}> PARENT_SCOPE)
endfunction()
mpcde_conv_build(conv_baseline 4 4)
mpcde_conv_build(conv_avx2 8 4 -mavx2 -mno-fma)
# Not -mno-fma here: clang takes it to switch AVX-512F off too (AVX-512F implies FMA there);
# -ffp-contract=off alone keeps every multiply and add apart.
mpcde_conv_build(conv_avx512 16 16 -mavx512f)

add_library(mpcde_detector_algo box_detector.cpp localization.cpp portable/portable_net.cpp portable/onnx_subset.proto
  ${MPCDE_CONV_OBJECTS})
protobuf_generate(TARGET mpcde_detector_algo LANGUAGE cpp)
target_include_directories(mpcde_detector_algo PUBLIC include PRIVATE portable ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(mpcde_detector_algo PUBLIC Eigen3::Eigen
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
