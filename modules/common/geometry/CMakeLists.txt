# Geometry on the circle shared by the modules and the simulator (header-only).
add_library(mpcde_geometry INTERFACE)
target_include_directories(mpcde_geometry INTERFACE include)

mpcde_add_test(geometry_test SOURCES angles_test.cpp LIBS mpcde_geometry)
