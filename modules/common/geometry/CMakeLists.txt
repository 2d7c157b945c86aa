# Geometry shared by the modules and the simulator: angles on the circle, the camera's view
# (header-only).
add_library(mpcde_geometry INTERFACE)
target_include_directories(mpcde_geometry INTERFACE include)
target_link_libraries(mpcde_geometry INTERFACE Eigen3::Eigen)

mpcde_add_test(geometry_test SOURCES angles_test.cpp camera_model_test.cpp LIBS mpcde_geometry)
