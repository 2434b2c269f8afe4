file(GLOB_RECURSE DYAD_DYNAMICS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(dyad_dynamics ${DYAD_DYNAMICS_SOURCES})
add_library(dyad::dynamics ALIAS dyad_dynamics)
set_target_properties(dyad_dynamics PROPERTIES EXPORT_NAME dynamics POSITION_INDEPENDENT_CODE ON)
target_include_directories(dyad_dynamics PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(dyad_dynamics PUBLIC dyad_assur PRIVATE $<BUILD_INTERFACE:dyad_warnings>)
