# Every dependency comes from Debian 12's packages (see docs/dependencies.md).
# Only what the configured libraries need is looked up here; each library's
# CMakeLists names the targets it links.
find_package(Threads REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
if(MICROSCATTER_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(MICROSCATTER_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()
# Debian's OpenImageIO CMake config names /usr/include/opencv4, which is absent
# unless OpenCV is installed (shared/DEPS.md pitfall 1): use pkg-config instead.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO IMPORTED_TARGET OpenImageIO)
find_package(CGAL REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
# bsdf: Embree traces rays on the CPU and builds the BVH the OpenCL kernels
# traverse; OpenCL (ICD loader; PoCL provides a CPU device) is optional.
find_package(embree 3 REQUIRED)
# bsdf: reads the XML BSDFs it exports (Radiance / WINDOW Klems matrices).
find_package(pugixml REQUIRED)
if(MICROSCATTER_ENABLE_OPENCL)
  find_package(OpenCL REQUIRED)
endif()
