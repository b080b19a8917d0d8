#pragma once
/// \file
/// Scene files and outputs (library partix::scene, on top of partix::partix).
#include "partix/io/csv.hpp"
#include "partix/partix.hpp"
#include "partix/scene/loader.hpp"
