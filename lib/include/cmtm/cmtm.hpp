// Umbrella header of the cmtm library.
#pragma once

#include "cmtm/data.hpp"
#include "cmtm/error.hpp"
#include "cmtm/generators.hpp"
#include "cmtm/json_model.hpp"
#include "cmtm/model.hpp"
#include "cmtm/model_source.hpp"
#include "cmtm/reference_dynamics.hpp"
#include "cmtm/so3.hpp"
#include "cmtm/spatial.hpp"
#include "cmtm/state.hpp"
#include "cmtm/urdf_loader.hpp"
#include "cmtm/version.hpp"
