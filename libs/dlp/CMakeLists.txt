# DLP slicing (thesis C4): exact grayscale coverage per voxel, cure-curve
# inversion, surface patterns, PNG stacks and SL1 archives. Embree (the ray
# engine), CGAL (self-intersections) and zlib (PNG and zip) stay private.
find_package(ZLIB REQUIRED)
microscatter_add_library(NAME dlp
    SOURCES
        printer.cpp
        coverage.cpp
        slice.cpp
        ray_engine.cpp
        cure.cpp
        pattern.cpp
        png.cpp
        zip.cpp
        output.cpp
        predict.cpp
        calibrate.cpp
        self_intersections.cpp
    PUBLIC_DEPS microscatter::core microscatter::microgeom
    PRIVATE_DEPS embree CGAL::CGAL TBB::tbb ZLIB::ZLIB Eigen3::Eigen fmt::fmt)
