# One test program per source file of libs/microgeom.
microscatter_add_test(NAME microgeom_preview SOURCES preview_test.cpp DEPS microscatter::microgeom)
microscatter_add_test(NAME microgeom_subdivide SOURCES subdivide_test.cpp DEPS microscatter::microgeom)
microscatter_add_test(NAME microgeom_normals SOURCES normals_test.cpp DEPS microscatter::microgeom CGAL::CGAL)
target_include_directories(test_microgeom_normals PRIVATE ${PROJECT_SOURCE_DIR}/libs/microgeom)
microscatter_add_test(NAME microgeom_heightmap SOURCES heightmap_test.cpp DEPS microscatter::microgeom)
microscatter_add_test(NAME microgeom_metrics SOURCES metrics_test.cpp DEPS microscatter::microgeom)
microscatter_add_test(NAME microgeom_procedural SOURCES procedural_test.cpp DEPS microscatter::microgeom)
microscatter_add_test(NAME microgeom_io SOURCES io_test.cpp DEPS microscatter::microgeom)
microscatter_add_test(NAME microgeom_cgal_bridge SOURCES cgal_bridge_test.cpp DEPS microscatter::microgeom CGAL::CGAL)
target_include_directories(test_microgeom_cgal_bridge PRIVATE ${PROJECT_SOURCE_DIR}/libs/microgeom)
microscatter_add_test(NAME microgeom_noise SOURCES noise_test.cpp DEPS microscatter::microgeom LABELS unit)
microscatter_add_test(NAME microgeom_noise_stats SOURCES noise_test.cpp DEPS microscatter::microgeom Eigen3::Eigen LABELS stats)
target_compile_definitions(test_microgeom_noise_stats PRIVATE MICROGEOM_NOISE_STATS=1)
# The tool end to end (what it prints about tiling, its Loop warning).
add_test(NAME microgeom_app
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app_test.sh $<TARGET_FILE:microgeom_app>
            ${CMAKE_CURRENT_BINARY_DIR}/app_test)
set_tests_properties(microgeom_app PROPERTIES LABELS unit TIMEOUT 120)
