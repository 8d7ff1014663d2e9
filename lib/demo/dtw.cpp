#include "demo/dtw.hpp"
