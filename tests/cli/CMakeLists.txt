# End-to-end tests of the bcid tool, run with Debian's /usr/bin/python3 (numpy, meshio).
find_program(BCID_SYSTEM_PYTHON /usr/bin/python3 NO_DEFAULT_PATH)
if(NOT BCID_SYSTEM_PYTHON)
    message(WARNING "/usr/bin/python3 not found: CLI tests disabled")
    return()
endif()
foreach(suite Info MeshBeam Simulate Register BadInput)
    add_test(NAME cli.${suite}
             COMMAND ${BCID_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.py
                     --bcid $<TARGET_FILE:bcid_cli> --source ${PROJECT_SOURCE_DIR} ${suite})
    set_tests_properties(cli.${suite} PROPERTIES TIMEOUT 300)
endforeach()
foreach(suite Evaluate EvaluateBadInput)
    add_test(NAME cli.evaluate.${suite}
             COMMAND ${BCID_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_evaluate.py
                     --bcid $<TARGET_FILE:bcid_cli> --source ${PROJECT_SOURCE_DIR} ${suite})
    set_tests_properties(cli.evaluate.${suite} PROPERTIES TIMEOUT 300)
endforeach()
# The generator of imperfect targets for the robustness benchmark (needs no bcid binary).
add_test(NAME cli.imperfect_target
         COMMAND ${BCID_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_imperfect_target.py
                 --source ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.imperfect_target PROPERTIES TIMEOUT 300)
