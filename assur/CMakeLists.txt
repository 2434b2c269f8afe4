file(GLOB_RECURSE DYAD_ASSUR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(dyad_assur ${DYAD_ASSUR_SOURCES})
add_library(dyad::assur ALIAS dyad_assur)
set_target_properties(dyad_assur PROPERTIES EXPORT_NAME assur POSITION_INDEPENDENT_CODE ON)
target_include_directories(dyad_assur PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(dyad_assur PUBLIC dyad_core PRIVATE Boost::graph PRIVATE $<BUILD_INTERFACE:dyad_warnings>)
