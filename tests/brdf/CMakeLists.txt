# One test program per source file of libs/brdf.
microscatter_add_test(NAME brdf_microfacet SOURCES microfacet_test.cpp DEPS microscatter::brdf LABELS stats)
microscatter_add_test(NAME brdf_ridged SOURCES ridged_test.cpp DEPS microscatter::brdf LABELS stats)
microscatter_add_test(NAME brdf_sinusoid SOURCES sinusoid_test.cpp DEPS microscatter::brdf LABELS stats)
microscatter_add_test(NAME brdf_slice SOURCES slice_test.cpp DEPS microscatter::brdf microscatter::bsdf LABELS unit)
microscatter_add_test(NAME brdf_contrast SOURCES contrast_test.cpp DEPS microscatter::brdf LABELS unit)
microscatter_add_test(NAME brdf_render SOURCES render_test.cpp DEPS microscatter::brdf LABELS unit)
microscatter_add_test(NAME brdf_simulated SOURCES simulated_test.cpp DEPS microscatter::brdf microscatter::bsdf microscatter::microgeom LABELS stats)
# The tool end to end.
add_test(NAME brdf_app
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/brdf_app_test.sh $<TARGET_FILE:brdf_app>
            ${CMAKE_CURRENT_BINARY_DIR}/brdf_app_test)
set_tests_properties(brdf_app PROPERTIES LABELS unit TIMEOUT 120)
