microscatter_add_app(NAME bsdfgen SOURCES main.cpp DEPS microscatter::bsdf microscatter::microgeom fmt::fmt)
