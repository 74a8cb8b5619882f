# The pytest suite of the Python module, one CTest test per file (label
# python), run with the build tree's package on PYTHONPATH. The tests compare
# the binding's numbers with the CLIs' and with python_reference, which calls
# the libraries from C++.
add_executable(python_reference reference.cpp)
target_link_libraries(python_reference PRIVATE microscatter::bsdf microscatter::brdf
                                               microscatter::mie microscatter::spectral)
microscatter_target_defaults(python_reference)

set(python_tests mie bsdf brdf microgeom spectral errors package examples)
foreach(name ${python_tests})
  add_test(NAME python.${name}
      COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
              ${CMAKE_CURRENT_SOURCE_DIR}/test_${name}.py)
  set_tests_properties(python.${name} PROPERTIES
      LABELS python
      TIMEOUT 300
      ENVIRONMENT
      "PYTHONPATH=${PROJECT_BINARY_DIR}/python;MICROSCATTER_BIN=${PROJECT_BINARY_DIR}/bin;MICROSCATTER_REFERENCE=$<TARGET_FILE:python_reference>;MICROSCATTER_SOURCE=${PROJECT_SOURCE_DIR};MICROSCATTER_BUILD=${PROJECT_BINARY_DIR};CMAKE_COMMAND=${CMAKE_COMMAND};MPLBACKEND=Agg;PYTHONDONTWRITEBYTECODE=1")
endforeach()
