microscatter_add_app(NAME bsdfgen SOURCES main.cpp export_command.cpp distributed.cpp DEPS
                         microscatter::bsdf microscatter::microgeom fmt::fmt)
# Distributed runs (mpirun -np N bsdfgen run ...), MICROSCATTER_ENABLE_MPI at the top.
if(MICROSCATTER_ENABLE_MPI)
  target_link_libraries(bsdfgen_app PRIVATE MPI::MPI_CXX)
  target_compile_definitions(bsdfgen_app PRIVATE MICROSCATTER_HAVE_MPI=1)
endif()
