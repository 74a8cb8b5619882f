# Lorenz–Mie scattering, size distributions, bulk optical properties and the
# inverse fit of reduced-scattering spectra (C2). Ceres stays private.
microscatter_add_library(NAME mie
    SOURCES
        sphere.cpp distribution.cpp fit.cpp presets.cpp
    PUBLIC_DEPS microscatter::core microscatter::spectral
    PRIVATE_DEPS fmt::fmt Ceres::ceres Eigen3::Eigen)
if(MICROSCATTER_SANITIZE)
  # Eigen allocates by hand under AddressSanitizer (__SANITIZE_ADDRESS__ turns
  # off EIGEN_MALLOC_ALREADY_ALIGNED) while Debian's uninstrumented libceres
  # uses malloc: Eigen objects crossing into Ceres would be freed the wrong way.
  target_compile_definitions(microscatter_mie PRIVATE EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
