#include "demo/filter.hpp"
