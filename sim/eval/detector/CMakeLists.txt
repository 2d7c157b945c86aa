# Labelled simulator scenes and the held-out evaluation: the training set, the tests on rendered
# scenes, the figures, the benchmark.
add_library(mpcde_detector_scenes scene_sampler.cpp evaluation.cpp)
target_include_directories(mpcde_detector_scenes PUBLIC include)
target_link_libraries(mpcde_detector_scenes PUBLIC mpcde_detector_algo mpcde_sim_world)

add_executable(mpcde-detector-dataset dataset_main.cpp)
target_link_libraries(mpcde-detector-dataset PRIVATE mpcde_detector_scenes CLI11::CLI11)

add_executable(mpcde-detector-eval eval_main.cpp)
target_link_libraries(mpcde-detector-eval PRIVATE mpcde_detector_scenes CLI11::CLI11)

mpcde_add_test(detector_world_test
  SOURCES box_detector_test.cpp detector_module_test.cpp
  LIBS mpcde_detector mpcde_detector_scenes)
target_compile_definitions(detector_world_test PRIVATE
  MPCDE_DETECTOR_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/test_data"
  MPCDE_DETECTOR_BIN="$<TARGET_FILE:mpcde-detector>")
add_dependencies(detector_world_test mpcde-detector)

mpcde_add_benchmark(detector_bench SOURCES detector_bench.cpp LIBS mpcde_detector_scenes)
