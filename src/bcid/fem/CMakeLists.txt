target_sources(bcid PRIVATE
    material.cpp
    tet_shape.cpp
    corotation.cpp
    hyperelastic.cpp
    element_stiffness.cpp
    element_stress.cpp
    corotational_model.cpp)
