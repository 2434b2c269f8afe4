#include <doctest/doctest.h>

#include "dyad/core/load.hpp"
