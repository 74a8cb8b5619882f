# One test program per source file of libs/bsdf.
microscatter_add_test(NAME bsdf_directions SOURCES directions_test.cpp DEPS microscatter::bsdf LABELS unit)
microscatter_add_test(NAME bsdf_material SOURCES material_test.cpp DEPS microscatter::bsdf LABELS unit)
microscatter_add_test(NAME bsdf_table SOURCES table_test.cpp DEPS microscatter::bsdf LABELS unit)
microscatter_add_test(NAME bsdf_file SOURCES file_test.cpp DEPS microscatter::bsdf LABELS unit)
microscatter_add_test(NAME bsdf_ttree SOURCES ttree_test.cpp DEPS microscatter::bsdf LABELS unit)
microscatter_add_test(NAME bsdf_export SOURCES export_test.cpp DEPS microscatter::bsdf microscatter::microgeom LABELS stats)
microscatter_add_test(NAME bsdf_tabulated SOURCES tabulated_test.cpp DEPS microscatter::bsdf LABELS stats)
microscatter_add_test(NAME bsdf_pictures SOURCES pictures_test.cpp DEPS microscatter::bsdf LABELS unit)
microscatter_add_test(NAME bsdf_simulate SOURCES simulate_test.cpp DEPS microscatter::bsdf microscatter::microgeom LABELS stats)
if(MICROSCATTER_ENABLE_OPENCL)
  microscatter_add_test(NAME bsdf_opencl_backend SOURCES opencl_backend_test.cpp DEPS microscatter::bsdf microscatter::microgeom LABELS stats)
  target_include_directories(test_bsdf_opencl_backend PRIVATE ${PROJECT_SOURCE_DIR}/libs/bsdf)
  microscatter_add_test(NAME bsdf_wave_opencl SOURCES wave_opencl_test.cpp DEPS microscatter::bsdf microscatter::microgeom LABELS unit)
endif()
add_test(NAME bsdfgen_app
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bsdfgen_test.sh $<TARGET_FILE:bsdfgen_app>
            ${CMAKE_CURRENT_BINARY_DIR}/bsdfgen_test)
set_tests_properties(bsdfgen_app PROPERTIES LABELS unit TIMEOUT 300)
microscatter_add_test(NAME bsdf_shading_normals SOURCES shading_normals_test.cpp DEPS microscatter::bsdf microscatter::microgeom LABELS unit)
target_include_directories(test_bsdf_shading_normals PRIVATE ${PROJECT_SOURCE_DIR}/libs/bsdf)
microscatter_add_test(NAME bsdf_wave SOURCES wave_test.cpp DEPS microscatter::bsdf microscatter::microgeom LABELS unit)
microscatter_add_test(NAME bsdf_wave_limit SOURCES wave_limit_test.cpp DEPS microscatter::bsdf microscatter::microgeom LABELS unit)
microscatter_add_test(NAME bsdf_analyze SOURCES analyze_test.cpp DEPS microscatter::bsdf microscatter::microgeom LABELS unit)
microscatter_add_test(NAME bsdf_wave_orders SOURCES wave_orders_test.cpp DEPS microscatter::bsdf microscatter::microgeom LABELS unit)
microscatter_add_test(NAME bsdf_rgl SOURCES rgl_test.cpp DEPS microscatter::bsdf microscatter::microgeom LABELS unit)
microscatter_add_test(NAME bsdf_folder SOURCES folder_test.cpp DEPS microscatter::bsdf microscatter::microgeom LABELS unit)
add_test(NAME bsdfgen_large
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bsdfgen_large_test.sh $<TARGET_FILE:bsdfgen_app>
            ${CMAKE_CURRENT_BINARY_DIR}/bsdfgen_large_test)
set_tests_properties(bsdfgen_large PROPERTIES LABELS unit TIMEOUT 300)
if(MICROSCATTER_ENABLE_MPI)
  add_test(NAME bsdfgen_mpi
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bsdfgen_large_test.sh $<TARGET_FILE:bsdfgen_app>
              ${CMAKE_CURRENT_BINARY_DIR}/bsdfgen_mpi_test ${MPIEXEC_EXECUTABLE})
  set_tests_properties(bsdfgen_mpi PROPERTIES LABELS mpi TIMEOUT 300 RUN_SERIAL TRUE)
endif()
