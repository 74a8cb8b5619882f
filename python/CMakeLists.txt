# The Python module: one extension, _microscatter, with a submodule per
# library, inside the pure-Python package `microscatter` that re-exports it.
# The package is assembled in ${CMAKE_CURRENT_BINARY_DIR}/microscatter, so
# PYTHONPATH=<build>/python imports it from the build tree.

set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/microscatter)

# NO_EXTRAS: no link-time optimisation (the static libraries are not built
# for it, and it would double the link time of every change).
pybind11_add_module(microscatter_python MODULE NO_EXTRAS
    src/module.cpp
    src/arrays.cpp
    src/spectral.cpp
    src/mie.cpp
    src/microgeom.cpp
    src/brdf.cpp
    src/bsdf.cpp)
set_target_properties(microscatter_python PROPERTIES
    OUTPUT_NAME _microscatter
    LIBRARY_OUTPUT_DIRECTORY ${package_dir})
target_include_directories(microscatter_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(microscatter_python PRIVATE
    microscatter::mie microscatter::bsdf microscatter::brdf microscatter::microgeom
    microscatter::spectral microscatter::core)
target_compile_definitions(microscatter_python PRIVATE MICROSCATTER_VERSION="${PROJECT_VERSION}")
microscatter_target_defaults(microscatter_python)

set(package_files
    __init__.py _errors.py mie.py bsdf.py brdf.py microgeom.py spectral.py py.typed
    __init__.pyi mie.pyi bsdf.pyi brdf.pyi microgeom.pyi spectral.pyi)
set(copied "")
foreach(file ${package_files})
  add_custom_command(OUTPUT ${package_dir}/${file}
      COMMAND ${CMAKE_COMMAND} -E copy_if_different
              ${CMAKE_CURRENT_SOURCE_DIR}/microscatter/${file} ${package_dir}/${file}
      DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/microscatter/${file})
  list(APPEND copied ${package_dir}/${file})
endforeach()
add_custom_target(microscatter_python_package ALL DEPENDS ${copied})
add_dependencies(microscatter_python microscatter_python_package)

# Installed beside the interpreter's own packages, relative to the prefix
# (Debian: lib/python3.X/dist-packages, which /usr/local's Python searches).
if(NOT DEFINED MICROSCATTER_PYTHON_INSTALL_DIR)
  execute_process(COMMAND ${Python_EXECUTABLE} -c
      "import sys; d='dist-packages' if any(p.endswith('dist-packages') for p in sys.path) else 'site-packages'; print(f'lib/python{sys.version_info[0]}.{sys.version_info[1]}/{d}')"
      OUTPUT_VARIABLE python_dir OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(MICROSCATTER_PYTHON_INSTALL_DIR ${python_dir} CACHE STRING
      "Where cmake --install puts the microscatter Python package (relative to the prefix)")
endif()
install(TARGETS microscatter_python LIBRARY DESTINATION ${MICROSCATTER_PYTHON_INSTALL_DIR}/microscatter
        COMPONENT python)
list(TRANSFORM package_files PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/microscatter/)
install(FILES ${package_files} DESTINATION ${MICROSCATTER_PYTHON_INSTALL_DIR}/microscatter
        COMPONENT python)
