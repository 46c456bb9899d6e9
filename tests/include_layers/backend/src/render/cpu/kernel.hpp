// A backend's private header, including the shared render part as it may.
#pragma once

#include "render/shared.hpp"
