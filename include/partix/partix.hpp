#pragma once
// Everything a host application needs to build and run a scene.
#include "partix/core/error.hpp"
#include "partix/core/particle_store.hpp"
#include "partix/forces/central_attractor.hpp"
#include "partix/forces/drag.hpp"
#include "partix/forces/springs.hpp"
#include "partix/forces/uniform_field.hpp"
#include "partix/integrate/integrator.hpp"
#include "partix/io/csv.hpp"
#include "partix/scene/loader.hpp"
#include "partix/scene/scene_desc.hpp"
#include "partix/system.hpp"
