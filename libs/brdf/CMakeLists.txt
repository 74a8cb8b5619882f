# Analytic BRDFs: microfacet models, the ridged model of C3, the sinusoid
# masking of C4 Appendix B.
microscatter_add_library(NAME brdf
    SOURCES
        # microfacet models
        microfacet.cpp
        # ridged (C3) and sinusoid (C4 App. B)
        ridged.cpp sinusoid.cpp
        # model by name, slices in bsdfgen's layout, C3's contrast study, pictures
        model.cpp slice.cpp contrast.cpp render.cpp
    PUBLIC_DEPS microscatter::core microscatter::spectral
    PRIVATE_DEPS fmt::fmt)
