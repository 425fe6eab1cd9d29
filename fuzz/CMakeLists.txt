# libFuzzer targets, one per input the tool parses (clang only; see README, Reliability).
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "BCID_BUILD_FUZZERS needs clang (libFuzzer): configure with CMAKE_CXX_COMPILER=clang++-14")
endif()
if(NOT BCID_BUILD_APP)
    message(FATAL_ERROR "BCID_BUILD_FUZZERS needs BCID_BUILD_APP (the JSON targets use app/config)")
endif()

# One object for every target: fuzz_input.cpp picks the input from the executable's name
# (fuzz_<name>), so the targets differ only at link time.
set(BCID_FUZZ_NAMES scene_json registration_json mesh_vtu mesh_vtk mesh_msh surface_stl
    surface_obj surface_ply surface_vtp surface_vtu surface_vtk cloud_xyz cloud_csv)
if(BCID_WITH_IMAGING)
    list(APPEND BCID_FUZZ_NAMES image_nii image_nii_gz image_nrrd image_mha)
endif()

add_library(bcid_fuzz_input OBJECT fuzz_input.cpp)
target_compile_definitions(bcid_fuzz_input PRIVATE
    BCID_FUZZ_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples"
    BCID_FUZZ_MSH_WARM_UP="${PROJECT_SOURCE_DIR}/fuzz/corpus/mesh_msh/cube41.msh")
if(BCID_WITH_GMSH)
    # mesh_msh's fork server uses the library's private Gmsh reader (src/bcid/mesh/io/).
    target_sources(bcid_fuzz_input PRIVATE gmsh_fork_server.cpp)
    target_include_directories(bcid_fuzz_input PRIVATE ${PROJECT_SOURCE_DIR}/src/bcid)
endif()
target_link_libraries(bcid_fuzz_input PUBLIC bcid_app_lib bcid::warnings)
foreach(name IN LISTS BCID_FUZZ_NAMES)
    add_executable(fuzz_${name} $<TARGET_OBJECTS:bcid_fuzz_input>)
    target_link_libraries(fuzz_${name} PRIVATE bcid_app_lib)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
endforeach()
# The scripts read the list of targets from here.
file(WRITE ${PROJECT_BINARY_DIR}/fuzz/targets.txt "")
foreach(name IN LISTS BCID_FUZZ_NAMES)
    file(APPEND ${PROJECT_BINARY_DIR}/fuzz/targets.txt "${name}\n")
endforeach()
