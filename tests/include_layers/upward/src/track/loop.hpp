// The tracker's layer including down, as it may.
#pragma once

#include <vector>

#include <handtrack/camera.hpp>

#include "core/value.hpp"
