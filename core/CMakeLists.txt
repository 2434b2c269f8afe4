file(GLOB_RECURSE DYAD_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(dyad_core ${DYAD_CORE_SOURCES})
add_library(dyad::core ALIAS dyad_core)
set_target_properties(dyad_core PROPERTIES EXPORT_NAME core POSITION_INDEPENDENT_CODE ON)
target_include_directories(dyad_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(dyad_core PUBLIC Eigen3::Eigen spdlog::spdlog fmt::fmt PRIVATE yaml-cpp $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> PRIVATE $<BUILD_INTERFACE:dyad_warnings>)
