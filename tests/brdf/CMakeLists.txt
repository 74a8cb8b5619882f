# One test program per source file of libs/brdf.
microscatter_add_test(NAME brdf_microfacet SOURCES microfacet_test.cpp DEPS microscatter::brdf LABELS stats)
microscatter_add_test(NAME brdf_ridged SOURCES ridged_test.cpp DEPS microscatter::brdf LABELS stats)
microscatter_add_test(NAME brdf_sinusoid SOURCES sinusoid_test.cpp DEPS microscatter::brdf LABELS stats)
