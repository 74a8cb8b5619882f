# Tabulated BSDF from an explicit microgeometry: geometric-optics path tracing
# (kernels/path.h, shared by the Embree and OpenCL backends), the BSDF file
# and its reader. The OpenCL kernels are embedded at build time.
set(bsdf_sources
    directions.cpp
    material.cpp
    table.cpp
    file.cpp
    folder.cpp
    tabulated.cpp
    pictures.cpp
    simulate.cpp
    shading_normals.cpp
    embree_scene.cpp
    embree_backend.cpp
    wave.cpp
    analyze.cpp
    klems.cpp
    merl.cpp
    displaced.cpp
    ttree.cpp
    window_xml.cpp
    rgl.cpp
    export.cpp)
set(bsdf_private_deps embree microscatter::spectral TBB::tbb PkgConfig::OIIO fmt::fmt nlohmann_json::nlohmann_json pugixml::pugixml)
if(MICROSCATTER_ENABLE_OPENCL)
  list(APPEND bsdf_sources opencl_backend.cpp)
  list(APPEND bsdf_private_deps OpenCL::OpenCL)
else()
  list(APPEND bsdf_sources opencl_disabled.cpp)
endif()
microscatter_add_library(NAME bsdf
    SOURCES ${bsdf_sources}
    EMBED kernels/path.h kernels/bvh.h kernels/trace.cl kernels/phase.h kernels/wave.cl
    PUBLIC_DEPS microscatter::core microscatter::microgeom microscatter::spectral microscatter::image
    PRIVATE_DEPS ${bsdf_private_deps})
target_include_directories(microscatter_bsdf PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
if(MICROSCATTER_ENABLE_OPENCL)
  target_compile_definitions(microscatter_bsdf PRIVATE CL_TARGET_OPENCL_VERSION=120)
endif()
