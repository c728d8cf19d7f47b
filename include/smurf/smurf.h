#pragma once
/// @file
/// The umbrella header: the whole public API of smurf.

#include "smurf/core/bounds.h"
#include "smurf/core/curvature.h"
#include "smurf/core/error.h"
#include "smurf/core/hit.h"
#include "smurf/core/hit_list.h"
#include "smurf/core/ray.h"
#include "smurf/core/smurf.h"
#include "smurf/core/smurf_point.h"
#include "smurf/core/vec.h"
#include "smurf/math/dual.h"
#include "smurf/math/functions.h"
#include "smurf/math/interval.h"
#include "smurf/math/jet.h"
#include "smurf/analytic/ana_smurf.h"
#include "smurf/render/camera.h"
#include "smurf/render/colormap.h"
#include "smurf/render/image.h"
#include "smurf/render/parallel.h"
#include "smurf/render/renderer.h"
