# Two libraries and the program:
#   partix::partix  store, spatial, forces, integrators, system, scene
#                   descriptions and generators: no file I/O, no TOML
#   partix::scene   TOML scene files and outputs, on top of partix::partix
#   partix          the command-line program
# Sources are collected by folder, so a plug-in is one new file: its
# PARTIX_PLUGIN registration is found by the build (cmake/PartixPlugins.cmake).
include(PartixPlugins)

set(_engine_dirs core plugin spatial forces integrate system scene colliders emit crowd)
set(PARTIX_ENGINE_SOURCES "")
foreach(dir IN LISTS _engine_dirs)
  file(GLOB _found CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  list(APPEND PARTIX_ENGINE_SOURCES ${_found})
endforeach()
list(SORT PARTIX_ENGINE_SOURCES)

add_library(partix ${PARTIX_ENGINE_SOURCES})
add_library(partix::partix ALIAS partix)
partix_collect_plugins(partix register_engine_plugins ${CMAKE_CURRENT_BINARY_DIR}/engine_plugins.cpp
                       ${PARTIX_ENGINE_SOURCES})
target_include_directories(partix PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(partix SYSTEM PUBLIC $<BUILD_INTERFACE:${RANDOM123_INCLUDE_DIR}>)
target_link_libraries(partix
  PUBLIC TBB::tbb nanoflann::nanoflann
  PRIVATE Eigen3::Eigen $<BUILD_INTERFACE:partix_flags>)
target_compile_features(partix PUBLIC cxx_std_20)

file(GLOB PARTIX_SCENE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/load/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp)
list(SORT PARTIX_SCENE_SOURCES)
add_library(partix_scene ${PARTIX_SCENE_SOURCES})
add_library(partix::scene ALIAS partix_scene)
set_target_properties(partix_scene PROPERTIES EXPORT_NAME scene)
partix_collect_plugins(partix_scene register_scene_plugins ${CMAKE_CURRENT_BINARY_DIR}/scene_plugins.cpp
                       ${PARTIX_SCENE_SOURCES})
target_link_libraries(partix_scene
  PUBLIC partix
  PRIVATE tomlplusplus::tomlplusplus HDF5::HDF5 PNG::PNG pugixml::pugixml $<BUILD_INTERFACE:partix_flags>)

# The distributed engine: MPI ranks around the single-rank one.
if(PARTIX_MPI)
  file(GLOB PARTIX_MPI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mpi/*.cpp)
  list(SORT PARTIX_MPI_SOURCES)
  add_library(partix_mpi ${PARTIX_MPI_SOURCES})
  add_library(partix::mpi ALIAS partix_mpi)
  set_target_properties(partix_mpi PROPERTIES EXPORT_NAME mpi)
  target_link_libraries(partix_mpi PUBLIC partix MPI::MPI_CXX PRIVATE $<BUILD_INTERFACE:partix_flags>)
endif()

if(PARTIX_BUILD_CLI)
  find_package(CLI11 REQUIRED)
  file(GLOB _cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
  add_executable(partix_cli ${_cli_sources})
  set_target_properties(partix_cli PROPERTIES OUTPUT_NAME partix)
  # toml++ for the documents `partix scale` grows (engine/load/document.hpp).
  target_link_libraries(partix_cli PRIVATE partix_scene tomlplusplus::tomlplusplus CLI11::CLI11 partix_flags)
  target_compile_definitions(partix_cli PRIVATE PARTIX_VERSION="${PROJECT_VERSION}")
  if(PARTIX_MPI)
    file(GLOB _cli_mpi_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/mpi/*.cpp)
    target_sources(partix_cli PRIVATE ${_cli_mpi_sources})
    target_link_libraries(partix_cli PRIVATE partix_mpi)
    target_compile_definitions(partix_cli PRIVATE PARTIX_HAVE_MPI=1)
  endif()
endif()
