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
# Output folders: reruns, killed and failed runs, determinism over runs and thread counts.
foreach(suite Reruns Killed Determinism)
    add_test(NAME cli.outputs.${suite}
             COMMAND ${BCID_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_outputs.py
                     --bcid $<TARGET_FILE:bcid_cli> --source ${PROJECT_SOURCE_DIR} ${suite})
    set_tests_properties(cli.outputs.${suite} PROPERTIES TIMEOUT 300)
endforeach()
# The image path: label surfaces, meshes of labels and surfaces, voxelizing, warping, Dice.
if(BCID_WITH_IMAGING)
    foreach(suite ImagePath ImagePathBadInput)
        add_test(NAME cli.imaging.${suite}
                 COMMAND ${BCID_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_imaging.py
                         --bcid $<TARGET_FILE:bcid_cli> --source ${PROJECT_SOURCE_DIR} ${suite})
        set_tests_properties(cli.imaging.${suite} PROPERTIES TIMEOUT 300)
    endforeach()
endif()
# The change of loads: a loaded source (gravity_source), against the truth.
add_test(NAME cli.change_of_loads
         COMMAND ${BCID_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_change_of_loads.py
                 --bcid $<TARGET_FILE:bcid_cli> --source ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.change_of_loads PROPERTIES TIMEOUT 300)
# bcid export: the scene's closed loop through bcid simulate, SOFA and FEBio parsed back, the CSV.
add_test(NAME cli.export
         COMMAND ${BCID_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_export.py
                 --bcid $<TARGET_FILE:bcid_cli> --source ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.export PROPERTIES TIMEOUT 300)
# Several configurations: change of loads onto each, absolute loads and the rest shape, predict.
foreach(suite AbsoluteLoads ConfigurationRuns)
    add_test(NAME cli.configurations.${suite}
             COMMAND ${BCID_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_configurations.py
                     --bcid $<TARGET_FILE:bcid_cli> --source ${PROJECT_SOURCE_DIR} ${suite})
    set_tests_properties(cli.configurations.${suite} PROPERTIES TIMEOUT 300)
endforeach()
# The README's table of bad inputs: each row run, its exit code and message checked.
add_test(NAME cli.bad_inputs
         COMMAND ${BCID_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs.py
                 --bcid $<TARGET_FILE:bcid_cli> --source ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.bad_inputs PROPERTIES TIMEOUT 300)
# The generator of imperfect targets for the robustness benchmark (needs no bcid binary).
add_test(NAME cli.imperfect_target
         COMMAND ${BCID_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_imperfect_target.py
                 --source ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.imperfect_target PROPERTIES TIMEOUT 300)
# The tool as a package: --version and licence, exit codes, the README's annotated configs,
# what summary.json records, progress as text and JSON lines, modules loaded on first use.
foreach(suite Version StartUp ExitCodes Report ReadmeConfigs Summary Progress)
    add_test(NAME cli.package.${suite}
             COMMAND ${BCID_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_package.py
                     --bcid $<TARGET_FILE:bcid_cli> --source ${PROJECT_SOURCE_DIR} ${suite})
    set_tests_properties(cli.package.${suite} PROPERTIES TIMEOUT 300)
endforeach()
# The report in headless Chromium (Debian chromium): console errors, the 3D view, the tables;
# the screenshot is kept in report-test/.
find_program(BCID_CHROMIUM chromium)
if(BCID_CHROMIUM)
    add_test(NAME report.browser
             COMMAND ${BCID_SYSTEM_PYTHON} ${PROJECT_SOURCE_DIR}/tests/report/test_report.py
                     --bcid $<TARGET_FILE:bcid_cli> --source ${PROJECT_SOURCE_DIR} --chromium ${BCID_CHROMIUM}
                     --keep ${PROJECT_BINARY_DIR}/report-test)
    set_tests_properties(report.browser PROPERTIES TIMEOUT 600)
else()
    message(WARNING "chromium not found: the report's browser test is not run")
endif()
