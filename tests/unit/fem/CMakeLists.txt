target_sources(bcid_tests PRIVATE
    test_material.cpp
    test_tet_shape.cpp
    test_corotation.cpp
    test_hyperelastic.cpp
    test_element_stiffness.cpp
    test_element_stress.cpp
    test_corotational_model.cpp)
