microscatter_add_app(NAME dlp-slice SOURCES main.cpp DEPS microscatter::dlp microscatter::image fmt::fmt)
