add_library(partix
  core/error.cpp
  core/parallel.cpp
  core/particle_store.cpp
  forces/central_attractor.cpp
  forces/boids.cpp
  forces/drag.cpp
  forces/flock_measures.cpp
  forces/springs.cpp
  forces/uniform_field.cpp
  integrate/explicit.cpp
  integrate/registry.cpp
  integrate/symplectic.cpp
  io/csv.cpp
  scene/build.cpp
  scene/loader.cpp
  scene/toml_reader.cpp
  spatial/kdtree.cpp
  spatial/neighbors.cpp
  spatial/uniform_grid.cpp
  spatial/verlet_list.cpp
  system/collider.cpp
  system/emitter.cpp
  system/neighbors_phase.cpp
  system/profile.cpp
  system/system.cpp
)
add_library(partix::partix ALIAS partix)
target_include_directories(partix PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(partix
  PUBLIC TBB::tbb
  PRIVATE Eigen3::Eigen tomlplusplus::tomlplusplus $<BUILD_INTERFACE:partix_flags>)
target_compile_features(partix PUBLIC cxx_std_20)

if(PARTIX_BUILD_CLI)
  find_package(CLI11 REQUIRED)
  add_executable(partix_cli cli/main.cpp cli/run.cpp cli/info.cpp cli/progress.cpp)
  set_target_properties(partix_cli PROPERTIES OUTPUT_NAME partix)
  target_link_libraries(partix_cli PRIVATE partix CLI11::CLI11 partix_flags)
endif()
