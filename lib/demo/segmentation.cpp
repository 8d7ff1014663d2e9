#include "demo/segmentation.hpp"
