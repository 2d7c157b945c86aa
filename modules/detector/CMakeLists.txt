# The detector: ONNX boxes by OpenCV DNN (only box_detector.cpp sees OpenCV), 3-D positions from
# depth, the LCM shell. The tools that make its training data and evaluate it on simulator
# scenes are in sim/eval/detector/.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc dnn)

add_library(mpcde_detector_algo box_detector.cpp localization.cpp)
target_include_directories(mpcde_detector_algo PUBLIC include)
target_link_libraries(mpcde_detector_algo PUBLIC Eigen3::Eigen PRIVATE opencv_core opencv_imgproc opencv_dnn)
target_compile_definitions(mpcde_detector_algo PRIVATE
  MPCDE_DETECTOR_MODEL="${CMAKE_CURRENT_SOURCE_DIR}/model/drone_detector.onnx")

add_library(mpcde_detector detector_module.cpp)
target_link_libraries(mpcde_detector PUBLIC mpcde_detector_algo mpcde_runtime)

add_executable(mpcde-detector main.cpp)
target_link_libraries(mpcde-detector PRIVATE mpcde_detector)

mpcde_add_test(detector_test SOURCES localization_test.cpp LIBS mpcde_detector_algo)
