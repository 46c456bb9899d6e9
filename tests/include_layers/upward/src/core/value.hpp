// A value type of the lowest layer that reaches up to the tracker's layer: the mistake.
#pragma once

#include <handtrack/errors.hpp>

#include "track/loop.hpp"
