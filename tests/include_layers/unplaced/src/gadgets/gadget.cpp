// A file of a folder the layer table does not place: the mistake.
#include "core/value.hpp"
