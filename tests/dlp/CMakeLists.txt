# One test program per source file of libs/dlp.
microscatter_add_test(NAME dlp_slice SOURCES slice_test.cpp DEPS microscatter::dlp)
target_include_directories(test_dlp_slice PRIVATE ${PROJECT_SOURCE_DIR}/libs/dlp)
# The bunny at C4's 2560×1600 (about 30 s in Release; skipped without the mesh).
microscatter_add_test(NAME dlp_bunny SOURCES bunny_test.cpp DEPS microscatter::dlp LABELS slow)
microscatter_add_test(NAME dlp_output SOURCES output_test.cpp DEPS microscatter::dlp)
target_include_directories(test_dlp_output PRIVATE ${PROJECT_SOURCE_DIR}/libs/dlp)
# The tool end to end (outputs, refusals before work, PrusaSlicer's archive if installed).
add_test(NAME dlp_app
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app_test.sh $<TARGET_FILE:dlp-slice_app>
            ${CMAKE_CURRENT_BINARY_DIR}/app_test)
set_tests_properties(dlp_app PROPERTIES LABELS unit TIMEOUT 300)
microscatter_add_test(NAME dlp_pattern SOURCES pattern_test.cpp DEPS microscatter::dlp)
