// A placed file that includes nothing of the library.
#pragma once

#include <vector>
