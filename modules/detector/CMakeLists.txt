# The detector: ONNX boxes by OpenCV DNN (only box_detector.cpp sees OpenCV), 3-D positions from
# depth, the LCM shell, the tools that make its training data and evaluate it.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc dnn)

add_library(mpcde_detector_algo box_detector.cpp localization.cpp)
target_include_directories(mpcde_detector_algo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mpcde_detector_algo PUBLIC Eigen3::Eigen PRIVATE opencv_core opencv_imgproc opencv_dnn)
target_compile_definitions(mpcde_detector_algo PRIVATE
  MPCDE_DETECTOR_MODEL="${CMAKE_CURRENT_SOURCE_DIR}/model/drone_detector.onnx")

add_library(mpcde_detector detector.cpp)
target_link_libraries(mpcde_detector PUBLIC mpcde_detector_algo mpcde_runtime)

add_executable(mpcde-detector main.cpp)
target_link_libraries(mpcde-detector PRIVATE mpcde_detector)

# Labelled simulator scenes and the held-out evaluation: the training set, the tests, the figures.
add_library(mpcde_detector_scenes scene_sampler.cpp evaluation.cpp)
target_link_libraries(mpcde_detector_scenes PUBLIC mpcde_detector_algo mpcde_sim_world)

add_executable(mpcde-detector-dataset dataset_main.cpp)
target_link_libraries(mpcde-detector-dataset PRIVATE mpcde_detector_scenes CLI11::CLI11)

add_executable(mpcde-detector-eval eval_main.cpp)
target_link_libraries(mpcde-detector-eval PRIVATE mpcde_detector_scenes CLI11::CLI11)

mpcde_add_test(detector_test
  SOURCES localization_test.cpp box_detector_test.cpp detector_test.cpp
  LIBS mpcde_detector mpcde_detector_scenes)
target_compile_definitions(detector_test PRIVATE
  MPCDE_DETECTOR_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/test_data"
  MPCDE_DETECTOR_BIN="$<TARGET_FILE:mpcde-detector>")
add_dependencies(detector_test mpcde-detector)

mpcde_add_benchmark(detector_bench SOURCES detector_bench.cpp LIBS mpcde_detector_scenes)
