# The report's assets in ${PROJECT_BINARY_DIR}/share/bcid/report (where bcid report looks,
# beside the tool; installed under share/bcid/report): Plotly from the npm registry, installed
# by `npm ci` from package-lock.json at build time, and the page's template and script.
find_program(BCID_NPM npm)
set(_assets ${PROJECT_BINARY_DIR}/share/bcid/report)
configure_file(src/template.html ${_assets}/template.html COPYONLY)
configure_file(src/report.js ${_assets}/report.js COPYONLY)
if(NOT BCID_NPM)
    message(WARNING "npm not found: bcid report will say that its assets are not installed")
    return()
endif()
set(_npm ${PROJECT_BINARY_DIR}/report-npm)
add_custom_command(
    OUTPUT ${_assets}/plotly.min.js ${_assets}/plotly.LICENSE
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_npm}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json ${_npm}
    COMMAND ${BCID_NPM} ci --prefix ${_npm} --no-audit --no-fund --loglevel=error
    COMMAND ${CMAKE_COMMAND} -E copy ${_npm}/node_modules/plotly.js-dist-min/plotly.min.js ${_assets}/plotly.min.js
    COMMAND ${CMAKE_COMMAND} -E copy ${_npm}/node_modules/plotly.js-dist-min/LICENSE ${_assets}/plotly.LICENSE
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
    COMMENT "npm ci: the report's libraries (Plotly)"
    VERBATIM)
add_custom_target(bcid_report_assets ALL DEPENDS ${_assets}/plotly.min.js ${_assets}/plotly.LICENSE)
install(DIRECTORY ${_assets} DESTINATION ${CMAKE_INSTALL_DATADIR}/bcid)
