// placeholder until the loader lands
#include "dyad/core/load.hpp"
