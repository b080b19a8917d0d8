#pragma once
/// \file
/// Everything a host application needs to build and run a scene in C++
/// (library partix::partix: no files, no TOML). Scene files and outputs are
/// partix/partix_scene.hpp (library partix::scene).
#include "partix/colliders/box.hpp"
#include "partix/colliders/plane.hpp"
#include "partix/core/error.hpp"
#include "partix/core/particle_store.hpp"
#include "partix/emit/shapes.hpp"
#include "partix/forces/boids.hpp"
#include "partix/forces/central_attractor.hpp"
#include "partix/forces/coulomb.hpp"
#include "partix/forces/drag.hpp"
#include "partix/forces/em_field.hpp"
#include "partix/forces/gravity.hpp"
#include "partix/forces/springs.hpp"
#include "partix/forces/uniform_field.hpp"
#include "partix/integrate/boris.hpp"
#include "partix/integrate/integrator.hpp"
#include "partix/plugin/registry.hpp"
#include "partix/scene/cloth.hpp"
#include "partix/scene/initial_conditions.hpp"
#include "partix/scene/orbit.hpp"
#include "partix/scene/rope.hpp"
#include "partix/scene/scene_desc.hpp"
#include "partix/scene/uniform_box.hpp"
#include "partix/system.hpp"
