#include "demo/synthesiser.hpp"
