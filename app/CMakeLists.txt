find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)

add_library(bcid_app_lib STATIC
    config/parse_scene.cpp
    config/json_reader.cpp
    commands/common.cpp
    commands/info.cpp
    commands/mesh.cpp
    commands/simulate.cpp)
target_include_directories(bcid_app_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bcid_app_lib
    PUBLIC bcid::bcid nlohmann_json::nlohmann_json CLI11::CLI11 spdlog::spdlog
    PRIVATE bcid::warnings)

add_executable(bcid_cli main.cpp)
set_target_properties(bcid_cli PROPERTIES OUTPUT_NAME bcid RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(bcid_cli PRIVATE bcid_app_lib bcid::warnings)
install(TARGETS bcid_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
