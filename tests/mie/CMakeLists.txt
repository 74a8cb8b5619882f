# One test program per source file of libs/mie.
microscatter_add_test(NAME mie_sphere SOURCES sphere_test.cpp DEPS microscatter::mie)
microscatter_add_test(NAME mie_distribution SOURCES distribution_test.cpp DEPS microscatter::mie)
# The fit's tests reach its private cost function (fit_internal.h) for
# ceres::GradientChecker.
microscatter_add_test(NAME mie_fit SOURCES fit_test.cpp DEPS microscatter::mie Ceres::ceres LABELS stats)
target_include_directories(test_mie_fit PRIVATE ${PROJECT_SOURCE_DIR}/libs/mie)
if(MICROSCATTER_SANITIZE)
  # As in libs/mie: match the uninstrumented libceres' Eigen allocation.
  target_compile_definitions(test_mie_fit PRIVATE EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
add_test(NAME mie_fit_app
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mie_fit_app_test.sh $<TARGET_FILE:mie-fit_app>
            ${CMAKE_CURRENT_BINARY_DIR}/mie_fit_app_test)
set_tests_properties(mie_fit_app PROPERTIES LABELS unit TIMEOUT 120)
