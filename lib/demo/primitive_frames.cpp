#include "demo/primitive_frames.hpp"
