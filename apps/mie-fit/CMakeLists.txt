microscatter_add_app(NAME mie-fit SOURCES main.cpp
    DEPS microscatter::mie microscatter::plot fmt::fmt)
