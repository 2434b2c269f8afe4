file(GLOB DYAD_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(dyad ${DYAD_CLI_SOURCES})
target_link_libraries(dyad PRIVATE dyad::dynamics CLI11::CLI11 nlohmann_json::nlohmann_json dyad_warnings)
install(TARGETS dyad RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
