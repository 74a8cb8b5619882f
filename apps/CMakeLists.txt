add_subdirectory(spectral)
add_subdirectory(microgeom)
add_subdirectory(bsdfgen)
