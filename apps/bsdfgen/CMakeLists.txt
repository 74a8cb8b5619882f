microscatter_add_app(NAME bsdfgen SOURCES main.cpp export_command.cpp DEPS
                         microscatter::bsdf microscatter::microgeom fmt::fmt)
