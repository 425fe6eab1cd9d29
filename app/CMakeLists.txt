find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)

add_library(bcid_app_lib STATIC
    config/parse_scene.cpp
    config/json_reader.cpp
    config/parse_registration.cpp
    commands/common.cpp
    commands/output_folder.cpp
    commands/info.cpp
    commands/mesh.cpp
    commands/simulate.cpp
    commands/register.cpp
    commands/evaluate.cpp
    commands/report.cpp
    commands/export.cpp
    commands/configurations.cpp
    commands/predict.cpp
    commands/imaging.cpp)
target_include_directories(bcid_app_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
set_target_properties(bcid_app_lib PROPERTIES POSITION_INDEPENDENT_CODE ON)  # the Python module links it
target_link_libraries(bcid_app_lib
    PUBLIC bcid::bcid nlohmann_json::nlohmann_json CLI11::CLI11 spdlog::spdlog TBB::tbb
    PRIVATE bcid::warnings)
if(BCID_WITH_IMAGING)
    target_link_libraries(bcid_app_lib PUBLIC bcid::imaging)
endif()

# The tool itself, and the dependency-free launcher `bcid` that sets OMP_THREAD_LIMIT before the
# tool's libraries load (see launcher.cpp).
add_executable(bcid_run main.cpp)
set_target_properties(bcid_run PROPERTIES OUTPUT_NAME bcid-run RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(bcid_run PRIVATE bcid_app_lib bcid::serial_openmp bcid::parallel_blas bcid::warnings)

add_executable(bcid_cli launcher.cpp)
set_target_properties(bcid_cli PROPERTIES OUTPUT_NAME bcid RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(bcid_cli PRIVATE bcid::warnings)
add_dependencies(bcid_cli bcid_run)
install(TARGETS bcid_cli bcid_run RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
