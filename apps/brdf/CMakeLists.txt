microscatter_add_app(NAME brdf SOURCES main.cpp DEPS microscatter::brdf microscatter::bsdf microscatter::image fmt::fmt)
