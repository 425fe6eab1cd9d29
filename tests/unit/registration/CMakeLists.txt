target_sources(bcid_tests PRIVATE
    test_sharp_features.cpp
    test_force_identification.cpp
    test_rigid_transform.cpp
    test_rigid_icp.cpp
    test_rigid_alignment.cpp
    test_registration.cpp
    test_registration_scenarios.cpp
    test_registration_regularised.cpp
    test_ideal_binding.cpp
    test_registration_organs.cpp
    test_rebinding.cpp
    test_hold_unmoved.cpp
    test_noise_level.cpp
    test_prepared_target.cpp
    test_attempt_plan.cpp
    test_noise_selection.cpp)
# Every test of these two is in scripts/sanitizer-skip.txt (over 1 s): the sanitizer build
# (BCID_SANITIZE) does not compile them.
if(NOT BCID_SANITIZE)
    target_sources(bcid_tests PRIVATE
        test_registration_targets.cpp
        test_registration_laws.cpp)
endif()
