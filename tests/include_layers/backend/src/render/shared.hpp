// The shared part of the renderer reaching into a backend's private header: the mistake.
#pragma once

#include <handtrack/renderer.hpp>

#include "render/cpu/kernel.hpp"
