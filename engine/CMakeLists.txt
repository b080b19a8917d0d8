add_library(partix
  core/error.cpp
  core/parallel.cpp
  core/particle_store.cpp
  forces/central_attractor.cpp
  forces/boids.cpp
  forces/boids_cells.cpp
  forces/drag.cpp
  forces/gravity_direct.cpp
  forces/gravity_tree.cpp
  forces/flock_measures.cpp
  forces/springs.cpp
  forces/uniform_field.cpp
  integrate/adaptive.cpp
  integrate/explicit.cpp
  integrate/implicit.cpp
  integrate/registry.cpp
  integrate/symplectic.cpp
  io/csv.cpp
  spatial/octree.cpp
  scene/build.cpp
  scene/initial_conditions.cpp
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
# The gravity sums are simd reductions (#pragma omp simd): their order is
# fixed at compile time, so results stay identical for any thread count.
set_source_files_properties(forces/gravity_direct.cpp forces/gravity_tree.cpp forces/boids_cells.cpp PROPERTIES COMPILE_OPTIONS -fopenmp-simd)

if(PARTIX_BUILD_CLI)
  find_package(CLI11 REQUIRED)
  add_executable(partix_cli cli/main.cpp cli/run.cpp cli/info.cpp cli/progress.cpp)
  set_target_properties(partix_cli PROPERTIES OUTPUT_NAME partix)
  target_link_libraries(partix_cli PRIVATE partix CLI11::CLI11 partix_flags)
endif()
