# One test program per source file of libs/dlp.
microscatter_add_test(NAME dlp_slice SOURCES slice_test.cpp DEPS microscatter::dlp)
target_include_directories(test_dlp_slice PRIVATE ${PROJECT_SOURCE_DIR}/libs/dlp)
# The bunny at C4's 2560×1600 (about 30 s in Release; skipped without the mesh).
microscatter_add_test(NAME dlp_bunny SOURCES bunny_test.cpp DEPS microscatter::dlp LABELS slow)
