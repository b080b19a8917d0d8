#pragma once
/// \file
/// Scene files and outputs (library partix::scene, on top of partix::partix).
#include "partix/io/checkpoint.hpp"
#include "partix/io/csv.hpp"
#include "partix/io/file_generator.hpp"
#include "partix/io/hdf5.hpp"
#include "partix/io/kernel_outputs.hpp"
#include "partix/io/line_chart.hpp"
#include "partix/io/particle_file.hpp"
#include "partix/io/render.hpp"
#include "partix/io/svg_plan.hpp"
#include "partix/partix.hpp"
#include "partix/scene/loader.hpp"
