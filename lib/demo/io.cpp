#include "demo/io.hpp"
