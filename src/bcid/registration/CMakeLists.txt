target_sources(bcid PRIVATE
    sharp_features.cpp
    binding.cpp
    mesh_features.cpp
    force_identification.cpp
    rigid_transform.cpp
    rigid_icp.cpp
    rigid_alignment.cpp
    prepared_target.cpp
    rebinding.cpp
    regularised.cpp
    row_builder.cpp
    approach.cpp
    exact_rows.cpp
    attempt_plan.cpp
    registration.cpp)
